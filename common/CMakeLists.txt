# What every participant shares: strict YAML configuration, CSV input, the scenario (load, validate, build).
pma_add_library(config
  SOURCES config_reader.cpp csv_table.cpp
  DEPS yaml-cpp Eigen3::Eigen)

pma_add_library(scenario
  SOURCES scenario.cpp
  DEPS pma::config pma::plant pma::plant_io pma::controller pma::disturb pma::reference nlohmann_json::nlohmann_json)
