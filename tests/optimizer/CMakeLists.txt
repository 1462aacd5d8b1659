pma_add_test(optimizer_test
  SOURCES search_space_test.cpp random_test.cpp solvers_test.cpp
  DEPS pma::optimizer)

pma_add_test(pma_tuning_test SOURCES pma_tuning_test.cpp DEPS pma::optimizer_io pma::scenario)

pma_add_test(tuning_config_test SOURCES tuning_config_test.cpp DEPS pma::optimizer_io)

# app/optimize_command.cpp compiled into the test (the `pma` program registers it in app/main.cpp).
pma_add_test(optimize_command_test
  SOURCES optimize_command_test.cpp ${PROJECT_SOURCE_DIR}/app/optimize_command.cpp
          ${PROJECT_SOURCE_DIR}/app/optimize_campaign.cpp ${PROJECT_SOURCE_DIR}/app/campaign_command.cpp
  DEPS pma::optimizer_io pma::scenario pma::sim pma::report pma::run_files pma::campaign pma::campaign_report
       pma::process CLI11::CLI11 fmt::fmt
       nlohmann_json::nlohmann_json)

pma_add_test(campaign_config_test SOURCES campaign_config_test.cpp DEPS pma::optimizer_io pma::scenario)

pma_add_test(campaign_store_test SOURCES campaign_store_test.cpp DEPS pma::campaign_store)

# app/campaign_command.cpp compiled in, as for optimize_command_test; one test also runs the built `pma` program.
pma_add_test(campaign_report_test
  SOURCES campaign_report_test.cpp ${PROJECT_SOURCE_DIR}/app/campaign_command.cpp
  DEPS pma::campaign_report CLI11::CLI11)
target_compile_definitions(campaign_report_test PRIVATE PMA_BINARY="$<TARGET_FILE:pma>")
add_dependencies(campaign_report_test pma)
