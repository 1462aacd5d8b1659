# The `pma` program: one subcommand per participant or tool. The subcommands are a library, so tests link them
# instead of compiling their sources again; the executable is main.cpp alone.
pma_add_library(app
  SOURCES simulate_command.cpp run_files.cpp node_commands.cpp run_command.cpp start_command.cpp disturb_command.cpp
          monitor_command.cpp optimize_command.cpp campaign_command.cpp optimize_campaign.cpp worker_command.cpp
          params_command.cpp cli_checks.cpp web_options.cpp web_controls.cpp
  DEPS pma::scenario pma::episode pma::output pma::tuning pma::optimizer_output pma::plant_node pma::controller_node
       pma::disturb_node pma::monitor_node pma::optimizer_node pma::web pma::process CLI11::CLI11 fmt::fmt spdlog::spdlog)

add_executable(pma main.cpp)
target_compile_definitions(pma PRIVATE PMA_VERSION="${PROJECT_VERSION}")
target_link_libraries(pma PRIVATE pma::app pma_warnings)
