# Adapter: run files. The per-step CSV, the JSON summary, gnuplot plots, staged (all-or-nothing) output.
pma_add_library(output SOURCES report.cpp DEPS pma::metrics nlohmann_json::nlohmann_json)
