# Composition: a scenario file (YAML, file:line errors) resolved and validated into the cores it builds, its
# resolved JSON; demonstration files (CSV, LASA .mat) for the learned models.
pma_add_library(scenario SOURCES scenario.cpp demonstration_io.cpp
  DEPS pma::config pma::plant pma::controller pma::disturb pma::reference nlohmann_json::nlohmann_json
  PRIVATE_DEPS PkgConfig::MATIO)
