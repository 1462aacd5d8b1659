pma_add_test(run_files_test SOURCES run_files_test.cpp DEPS pma::monitor_node)
