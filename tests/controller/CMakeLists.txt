pma_add_test(controller_test
  SOURCES pma_test.cpp clf_test.cpp ipi_test.cpp pid_test.cpp controller_test.cpp
  DEPS pma::controller pma::plant)
