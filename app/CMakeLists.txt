# The `pma` program: one subcommand per participant or tool.
add_executable(pma main.cpp simulate_command.cpp node_commands.cpp run_command.cpp disturb_command.cpp monitor_command.cpp optimize_command.cpp
  campaign_command.cpp optimize_campaign.cpp worker_command.cpp)
target_include_directories(pma PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(pma PRIVATE PMA_VERSION="${PROJECT_VERSION}" PMA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(pma PRIVATE pma::scenario pma::sim pma::report pma::run_files pma::plant_node pma::controller_node pma::injector pma::monitor_node pma::optimizer_io pma::campaign_report pma::campaign pma::tuning_dds pma::process
  CLI11::CLI11 fmt::fmt spdlog::spdlog pma_warnings)
