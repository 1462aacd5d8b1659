# Ground: strict YAML reading with file:line errors, the configuration error type, CSV tables, and the parameter
# tables (schema) that reading, validation, resolved JSON and documentation derive from.
pma_add_library(config SOURCES config_reader.cpp csv_table.cpp schema.cpp
  DEPS yaml-cpp Eigen3::Eigen nlohmann_json::nlohmann_json)
