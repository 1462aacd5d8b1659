pma_add_test(shipped_scenarios_test SOURCES shipped_scenarios_test.cpp DEPS pma::scenario pma::episode)
