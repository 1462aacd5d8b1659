# What every participant shares: strict YAML configuration, CSV input, the scenario (load, validate, build).
pma_add_library(config
  SOURCES config_reader.cpp csv_table.cpp
  DEPS yaml-cpp Eigen3::Eigen)

pma_add_library(scenario
  SOURCES scenario.cpp
  DEPS pma::config pma::plant pma::plant_io pma::controller pma::disturb pma::reference nlohmann_json::nlohmann_json)

# DDS plumbing: the only library that creates Fast DDS entities. Participants build on it.
pma_add_library(dds SOURCES dds/dds_node.cpp dds/messages.cpp dds/health.cpp DEPS pma::idl fastrtps fastcdr Eigen3::Eigen)

# Child processes started and stopped by PID, their output in a log file (the orchestrator and system tests).
pma_add_library(process SOURCES child_process.cpp)
