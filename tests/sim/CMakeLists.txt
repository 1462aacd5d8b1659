pma_add_test(sim_test SOURCES episode_test.cpp DEPS pma::sim pma::plant pma::controller pma::reference pma::scenario)
