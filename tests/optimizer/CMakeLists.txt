pma_add_test(optimizer_test
  SOURCES search_space_test.cpp random_test.cpp solvers_test.cpp
  DEPS pma::optimizer)

pma_add_test(pma_tuning_test SOURCES pma_tuning_test.cpp DEPS pma::optimizer_io pma::scenario)

pma_add_test(tuning_config_test SOURCES tuning_config_test.cpp DEPS pma::optimizer_io)

# app/optimize_command.cpp compiled into the test (the `pma` program registers it in app/main.cpp).
pma_add_test(optimize_command_test
  SOURCES optimize_command_test.cpp ${PROJECT_SOURCE_DIR}/app/optimize_command.cpp
  DEPS pma::optimizer_io pma::scenario pma::sim pma::report pma::run_files CLI11::CLI11 fmt::fmt
       nlohmann_json::nlohmann_json)
