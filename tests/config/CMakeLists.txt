pma_add_test(config_test SOURCES config_reader_test.cpp csv_table_test.cpp DEPS pma::config)
