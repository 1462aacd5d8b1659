# Pure in-process episode runner.
pma_add_library(sim SOURCES episode.cpp DEPS pma::plant pma::controller pma::disturb pma::metrics)
