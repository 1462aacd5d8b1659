pma_add_test(scenario_test SOURCES scenario_test.cpp DEPS pma::scenario)
pma_add_test(demonstration_io_test SOURCES demonstration_io_test.cpp DEPS pma::scenario PkgConfig::MATIO)
pma_add_test(schema_test SOURCES schema_test.cpp DEPS pma::scenario)
