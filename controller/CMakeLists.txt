# Pure controller core: one Controller interface, the PMA and the comparison laws. No DDS, no I/O.
pma_add_library(controller
  SOURCES controller.cpp open_loop.cpp pma.cpp clf.cpp ipi.cpp pid.cpp
  DEPS pma::plant Eigen3::Eigen)

# The controller participant (DDS node).
pma_add_library(controller_node SOURCES controller_node.cpp DEPS pma::dds pma::scenario spdlog::spdlog)
