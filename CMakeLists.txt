cmake_minimum_required(VERSION 3.25)
project(pma_ds_control VERSION 0.1.0 LANGUAGES CXX)

# Para-model agent (PMA) control of dynamical-system reaching motions, distributed over Fast DDS.
# Layout: one folder per participant (plant/, controller/, disturb/, monitor/, optimizer/), each holding a pure
# core library (no DDS, no I/O) and later its DDS node; common/ holds what every participant shares.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(PMA_WERROR "Treat warnings as errors (CI)" OFF)
option(PMA_BUILD_TESTS "Build the GoogleTest suite" ON)
option(PMA_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
find_package(NLopt REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)

# Warnings for our own targets only (generated IDL code gets none of them).
add_library(pma_warnings INTERFACE)
target_compile_options(pma_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
  # GCC 12 false positive on std::string concatenation at -O3 (GCC bug 105651).
  $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
if(PMA_WERROR)
  target_compile_options(pma_warnings INTERFACE -Werror)
endif()

# pma_add_library(<name> SOURCES ... DEPS ...): a library pma_<name> with alias pma::<name>; headers are included
# as "<folder>/<file>.hpp" from the repository root.
function(pma_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(pma_${name} ${ARG_SOURCES})
  add_library(pma::${name} ALIAS pma_${name})
  target_include_directories(pma_${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(pma_${name} PUBLIC ${ARG_DEPS} PRIVATE pma_warnings)
endfunction()

add_subdirectory(idl)
add_subdirectory(common)
add_subdirectory(plant)
add_subdirectory(controller)
add_subdirectory(disturb)
add_subdirectory(reference)
add_subdirectory(monitor)
add_subdirectory(sim)
add_subdirectory(optimizer)
add_subdirectory(app)

if(PMA_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()

if(PMA_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
