# Participant: the controller over DDS.
pma_add_library(controller_node SOURCES controller_node.cpp
  DEPS pma::transport pma::scenario pma::runtime pma::process spdlog::spdlog)
