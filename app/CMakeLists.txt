# The `pma` program: one subcommand per participant or tool.
add_executable(pma main.cpp simulate_command.cpp)
target_include_directories(pma PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(pma PRIVATE PMA_VERSION="${PROJECT_VERSION}")
target_link_libraries(pma PRIVATE pma::scenario pma::sim pma::report CLI11::CLI11 fmt::fmt pma_warnings)
