# Participant: the plant over DDS.
pma_add_library(plant_node SOURCES plant_node.cpp
  DEPS pma::transport pma::scenario pma::runtime pma::process spdlog::spdlog)
