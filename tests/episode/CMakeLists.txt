pma_add_test(episode_test SOURCES episode_test.cpp DEPS pma::episode pma::reference pma::scenario)
