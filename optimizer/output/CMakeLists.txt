# Adapter: a tuning's history CSV and plot; a campaign's SQLite store (WAL, every evaluation durable as it
# completes) and its report.
pma_add_library(optimizer_output SOURCES tuning_report.cpp campaign_store.cpp campaign_report.cpp
  DEPS pma::optimizer pma::output SQLite::SQLite3 fmt::fmt nlohmann_json::nlohmann_json)
