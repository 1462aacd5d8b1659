pma_add_test(scenario_test SOURCES scenario_test.cpp plant_safety_test.cpp DEPS pma::scenario)
pma_add_test(demonstration_io_test SOURCES demonstration_io_test.cpp demonstration_limits_test.cpp mat_bounds_test.cpp
  DEPS pma::scenario PkgConfig::MATIO ZLIB::ZLIB)
pma_add_test(schema_test SOURCES schema_test.cpp DEPS pma::scenario)
pma_add_test(start_scenario_test SOURCES start_scenario_test.cpp DEPS pma::scenario pma::episode)
# docs/parameters.md is generated from the parameter tables; this fails, printing the command that regenerates it,
# when the committed file differs from what `pma params --markdown` prints.
add_test(NAME parameters_doc_is_current
  COMMAND ${CMAKE_COMMAND} -DPMA=$<TARGET_FILE:pma> -DDOC=${PROJECT_SOURCE_DIR}/docs/parameters.md
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/parameters.md -P ${CMAKE_CURRENT_SOURCE_DIR}/check_parameters_doc.cmake)
