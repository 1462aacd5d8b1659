# The optimizer participant's pure core: search space, evaluator and history, BFO-style search, multistart, the NLopt
# backend, and the PMA tuning objective (SPEC section 6). No I/O, no DDS.
# Debian's libnlopt-cxx-dev installs its C++ library as a second package named "NLopt" (cmake/nlopt_cxx) beside the
# C one the top level finds (cmake/nlopt); load its target NLopt::nlopt_cxx from there unless it is already known.
if(NOT TARGET NLopt::nlopt_cxx)
  find_package(nlopt_cxx CONFIG REQUIRED NAMES NLopt HINTS "${NLopt_DIR}/../nlopt_cxx")
  if(NOT TARGET NLopt::nlopt_cxx)
    message(FATAL_ERROR "NLopt's C++ library (target NLopt::nlopt_cxx, package libnlopt-cxx-dev) was not found; "
                        "set nlopt_cxx_DIR to the folder of its NLoptConfig.cmake")
  endif()
endif()

pma_add_library(optimizer
  SOURCES search_space.cpp random.cpp evaluator.cpp bfo_search.cpp multistart.cpp algorithm.cpp nlopt_solver.cpp
          optimize.cpp pma_objective.cpp
  DEPS pma::scenario pma::sim NLopt::nlopt_cxx)

# I/O around the core for `pma optimize`: the YAML section and command-line parsing, the campaign file, the history
# CSV, the plot.
pma_add_library(optimizer_io
  SOURCES tuning_config.cpp campaign_config.cpp tuning_report.cpp
  DEPS pma::optimizer pma::config pma::report nlohmann_json::nlohmann_json)

# The SQLite store of a tuning campaign (studies and every evaluation, durable as they complete) and its report.
find_package(SQLite3 REQUIRED)
pma_add_library(campaign_store SOURCES campaign_store.cpp DEPS SQLite::SQLite3 nlohmann_json::nlohmann_json)
pma_add_library(campaign_report
  SOURCES campaign_report.cpp
  DEPS pma::campaign_store pma::report fmt::fmt nlohmann_json::nlohmann_json)

# Distributed evaluations over DDS: the optimizer's worker pool and the `pma worker` participant.
pma_add_library(tuning_dds
  SOURCES worker_pool.cpp worker_node.cpp
  DEPS pma::optimizer pma::dds pma::process pma::scenario spdlog::spdlog)

# The campaign runner: studies concurrently over the pool, every evaluation stored as it comes, resumable.
pma_add_library(campaign
  SOURCES campaign.cpp
  DEPS pma::tuning_dds pma::campaign_store pma::optimizer_io spdlog::spdlog)
