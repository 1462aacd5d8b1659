# Adapter: the monitor's web view (HTTP server, page, event streams) over the monitor's LiveRuns snapshot, its
# output folder and the campaign databases; no DDS.
pma_add_library(web SOURCES live_runs.cpp run_archive.cpp campaign_view.cpp web_server.cpp page.cpp
  DEPS pma::metrics pma::optimizer_output nlohmann_json::nlohmann_json
  PRIVATE_DEPS PkgConfig::HTTPLIB)
if(PMA_CHARTJS_PATH)
  target_compile_definitions(pma_web PRIVATE PMA_CHARTJS_PATH="${PMA_CHARTJS_PATH}")
endif()
