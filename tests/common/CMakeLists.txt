pma_add_test(scenario_test
  SOURCES config_reader_test.cpp scenario_test.cpp csv_table_test.cpp
  DEPS pma::scenario pma::config)
pma_add_test(process_test
  SOURCES cpu_affinity_test.cpp
  DEPS pma::process)
