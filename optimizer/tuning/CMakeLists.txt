# Composition: the PMA tuning objective over a scenario, the optimizer section of a YAML and its command-line form,
# the campaign file; their parameter tables (*_schema.cpp).
pma_add_library(tuning SOURCES pma_objective.cpp tuning_config.cpp tuning_schema.cpp campaign_config.cpp
  campaign_schema.cpp
  DEPS pma::optimizer pma::scenario pma::episode pma::config nlohmann_json::nlohmann_json)
