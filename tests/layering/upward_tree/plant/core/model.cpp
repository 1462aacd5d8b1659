// A pure core that includes the DDS layer: the layering check must name this file and the edge.
#include "plant/core/model.hpp"
#include "transport/dds_node.hpp"
