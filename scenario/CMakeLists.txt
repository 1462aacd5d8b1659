# Composition: a scenario file (YAML, file:line errors) read through the parameter tables of its components
# (*_schema.cpp), validated and built into the cores, its resolved JSON; demonstration files (CSV, LASA .mat) for the
# learned models.
pma_add_library(scenario
  SOURCES scenario.cpp scenario_schema.cpp plant_schema.cpp reference_schema.cpp controller_schema.cpp
          disturbance_schema.cpp demonstration_io.cpp mat_bounds.cpp gmr_model.cpp
  DEPS pma::config pma::plant pma::controller pma::disturb pma::reference pma::runtime nlohmann_json::nlohmann_json
  PRIVATE_DEPS PkgConfig::MATIO ZLIB::ZLIB)
