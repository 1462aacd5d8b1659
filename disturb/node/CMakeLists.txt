# Participant: the disturbance injector and gains client over DDS.
pma_add_library(disturb_node SOURCES injector.cpp DEPS pma::transport pma::scenario pma::process spdlog::spdlog)
