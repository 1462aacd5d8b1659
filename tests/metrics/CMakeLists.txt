pma_add_test(metrics_test SOURCES loop_statistics_test.cpp metrics_test.cpp DEPS pma::metrics)
