pma_add_test(pma_cli_test SOURCES pma_cli_test.cpp DEPS nlohmann_json::nlohmann_json)
target_compile_definitions(pma_cli_test PRIVATE PMA_BINARY="$<TARGET_FILE:pma>")
add_dependencies(pma_cli_test pma)
