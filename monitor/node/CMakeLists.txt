# Participant: the monitor over DDS; records every run it observes into the same files as `pma simulate`.
pma_add_library(monitor_node SOURCES monitor_node.cpp run_files.cpp status_line.cpp
  DEPS pma::runtime pma::transport pma::scenario pma::output pma::web spdlog::spdlog)
