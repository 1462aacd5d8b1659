# Core: one Controller interface; the PMA law and the comparison laws (open loop, CLF, iPI, PID).
pma_add_library(controller SOURCES controller.cpp open_loop.cpp pma.cpp clf.cpp ipi.cpp pid.cpp
  DEPS pma::plant Eigen3::Eigen)
