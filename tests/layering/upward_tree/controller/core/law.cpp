// A pure core that does file I/O: the layering check must refuse <fstream>.
#include <fstream>
#include <vector>
#include <Eigen/Core>
