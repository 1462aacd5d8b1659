pma_add_test(monitor_test SOURCES loop_statistics_test.cpp metrics_test.cpp DEPS pma::metrics)
