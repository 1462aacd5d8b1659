// A pure core that does file I/O: the layering check must refuse <fstream>.
#include <Eigen/Core>
#include <fstream>
#include <vector>
