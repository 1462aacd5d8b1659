pma_add_test(config_test SOURCES config_reader_test.cpp csv_table_test.cpp yaml_limits_test.cpp
  data_file_limits_test.cpp DEPS pma::config)
