pma_add_test(optimizer_test
  SOURCES search_space_test.cpp random_test.cpp solvers_test.cpp scheduler_test.cpp
  DEPS pma::optimizer)

pma_add_test(pma_tuning_test SOURCES pma_tuning_test.cpp DEPS pma::tuning pma::optimizer_output)

pma_add_test(tuning_config_test SOURCES tuning_config_test.cpp DEPS pma::tuning pma::optimizer_output)

# app/optimize_command.cpp compiled into the test (the `pma` program registers it in app/main.cpp).
pma_add_test(optimize_command_test SOURCES optimize_command_test.cpp DEPS pma::app nlohmann_json::nlohmann_json)

pma_add_test(campaign_config_test SOURCES campaign_config_test.cpp DEPS pma::tuning pma::optimizer_output)

pma_add_test(campaign_store_test SOURCES campaign_store_test.cpp DEPS pma::optimizer_output)

# app/campaign_command.cpp compiled in, as for optimize_command_test; one test also runs the built `pma` program.
pma_add_test(campaign_report_test
  SOURCES campaign_report_test.cpp
  DEPS pma::app)
target_compile_definitions(campaign_report_test PRIVATE PMA_BINARY="$<TARGET_FILE:pma>")
add_dependencies(campaign_report_test pma)

pma_add_test(tuning_messages_test SOURCES tuning_messages_test.cpp DEPS pma::optimizer_node)

pma_add_test(worker_name_test SOURCES worker_name_test.cpp DEPS pma::optimizer_node)
