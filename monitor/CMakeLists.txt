# Pure metrics core (SPEC section 6).
pma_add_library(metrics SOURCES metrics.cpp loop_statistics.cpp DEPS Eigen3::Eigen)

# Run outputs (I/O): CSV, JSON summary, gnuplot plots, staged writing.
pma_add_library(report SOURCES report.cpp DEPS pma::metrics pma::sim nlohmann_json::nlohmann_json)

# The monitor participant (DDS node): records every run it observes into the same output as `pma simulate`.
pma_add_library(monitor_node SOURCES monitor_node.cpp DEPS pma::dds pma::scenario pma::report spdlog::spdlog)

# One in-process run of a scenario and its files (pma simulate, pma optimize).
pma_add_library(run_files SOURCES run_files.cpp DEPS pma::scenario pma::sim pma::report)
