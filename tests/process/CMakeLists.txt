pma_add_test(process_test SOURCES cpu_affinity_test.cpp DEPS pma::process)
