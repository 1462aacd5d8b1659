# Ground: strict YAML reading with file:line errors, the configuration error type, CSV tables.
pma_add_library(config SOURCES config_reader.cpp csv_table.cpp DEPS yaml-cpp Eigen3::Eigen)
