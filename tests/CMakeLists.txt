# pma_add_test(<name> [SERIAL] SOURCES ... DEPS ...): one GoogleTest executable, each TEST registered with ctest.
# Tests run from the repository root so that scenario paths resolve as in the README. SERIAL tests (those that
# start processes and measure time) never run beside another test on the 2 cores.
set(PMA_TESTS_INCLUDE_ROOT ${PROJECT_BINARY_DIR}/include/tests)
file(MAKE_DIRECTORY ${PMA_TESTS_INCLUDE_ROOT})
file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR} ${PMA_TESTS_INCLUDE_ROOT}/tests SYMBOLIC)

# Test code is compiled with -O1 and one precompiled header (GoogleTest, Eigen, the standard library), which
# together halve a test file's compile time (docs/performance.md, "Clean build"). The code under test is the
# libraries', built as configured; -O1 changes no floating-point result (no fast-math, no contraction on x86-64
# without FMA), and the pinned numbers of the suite say so.
set(PMA_TEST_OPTIMIZATION -O1)
add_library(pma_test_pch OBJECT ${CMAKE_CURRENT_SOURCE_DIR}/support/pch.cpp)
target_link_libraries(pma_test_pch PRIVATE GTest::gtest GTest::gmock Eigen3::Eigen pma_warnings)
target_compile_options(pma_test_pch PRIVATE ${PMA_TEST_OPTIMIZATION})
target_compile_definitions(pma_test_pch PRIVATE PMA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_precompile_headers(pma_test_pch PRIVATE <gtest/gtest.h> <gmock/gmock.h> <Eigen/Dense> <algorithm> <chrono>
  <filesystem> <functional> <map> <memory> <optional> <string> <vector>)

function(pma_add_test name)
  cmake_parse_arguments(ARG "SERIAL" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest_main GTest::gmock Eigen3::Eigen pma_warnings)
  target_compile_options(${name} PRIVATE ${PMA_TEST_OPTIMIZATION})
  target_precompile_headers(${name} REUSE_FROM pma_test_pch)
  # Tests include their own helpers as "tests/support/..."; project headers only through the libraries they link.
  target_include_directories(${name} PRIVATE ${PMA_TESTS_INCLUDE_ROOT})
  target_compile_definitions(${name} PRIVATE PMA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set(serial FALSE)
  if(ARG_SERIAL)
    set(serial TRUE)
  endif()
  gtest_discover_tests(${name} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60
    PROPERTIES TIMEOUT 300 RUN_SERIAL ${serial})
endfunction()

add_subdirectory(layering)
add_subdirectory(config)
add_subdirectory(process)
add_subdirectory(metrics)
add_subdirectory(plant)
add_subdirectory(controller)
add_subdirectory(disturb)
add_subdirectory(episode)
add_subdirectory(runtime)
add_subdirectory(transport)
add_subdirectory(output)
add_subdirectory(scenario)
add_subdirectory(scenarios)
add_subdirectory(app)
add_subdirectory(monitor)
add_subdirectory(system)
add_subdirectory(optimizer)
add_subdirectory(web)
add_subdirectory(fuzz)
add_subdirectory(install)
add_subdirectory(docker)
