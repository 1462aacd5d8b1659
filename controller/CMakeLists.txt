# Pure controller core: one Controller interface, the PMA and the comparison laws. No DDS, no I/O.
pma_add_library(controller
  SOURCES controller.cpp open_loop.cpp pma.cpp clf.cpp ipi.cpp pid.cpp
  DEPS pma::plant Eigen3::Eigen)
