cmake_minimum_required(VERSION 3.25)
project(pma_ds_control VERSION 0.1.0 LANGUAGES CXX)

# Para-model agent (PMA) control of dynamical-system reaching motions, distributed over Fast DDS.
# Layout: one folder per layer of the shared code (config/, metrics/, episode/, scenario/, transport/, output/, ...)
# and one per participant (plant/, controller/, disturb/, monitor/, optimizer/), a participant's folder split by
# layer into core/ (pure: no DDS, no I/O) and node/ (its DDS participant). cmake/layers.cmake is the table.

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
# The libFuzzer targets of tests/fuzz/ (clang with -fsanitize=fuzzer-no-link,...: scripts/fuzz.sh sets it up).
option(PMA_FUZZ "Build the libFuzzer targets (scripts/fuzz.sh)" OFF)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
find_package(NLopt REQUIRED)
# Debian's libnlopt-cxx-dev installs its C++ library as a second package named "NLopt" (cmake/nlopt_cxx) beside the
# C one found above (cmake/nlopt); load its target NLopt::nlopt_cxx from there unless it is already known.
if(NOT TARGET NLopt::nlopt_cxx)
  find_package(nlopt_cxx CONFIG REQUIRED NAMES NLopt HINTS "${NLopt_DIR}/../nlopt_cxx")
  if(NOT TARGET NLopt::nlopt_cxx)
    message(FATAL_ERROR "NLopt's C++ library (target NLopt::nlopt_cxx, package libnlopt-cxx-dev) was not found; "
                        "set nlopt_cxx_DIR to the folder of its NLoptConfig.cmake")
  endif()
endif()
find_package(SQLite3 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)
find_package(ZLIB REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_file(PMA_CHARTJS_PATH chart.min.js PATHS /usr/share/javascript/chart.js NO_DEFAULT_PATH)

# Warnings for our own targets only (generated IDL code gets none of them).
add_library(pma_warnings INTERFACE)
target_compile_options(pma_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
  # GCC 12 false positive on std::string concatenation at -O3 (GCC bug 105651).
  $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
if(PMA_WERROR)
  target_compile_options(pma_warnings INTERFACE -Werror)
endif()

include(cmake/layers.cmake)
include(cmake/install_layout.cmake)

# pma_add_library(<name> SOURCES ... [DEPS ...] [PRIVATE_DEPS ...]): library pma_<name>, alias pma::<name>, made of the
# folder it is declared in, one library per folder of the layer table (cmake/layers.cmake). Its include root holds
# only that folder, so a file includes "plant/core/ds_plant.hpp" exactly when its library links pma::plant; every
# pma:: dependency must be an edge the table allows, and a core links no external library but Eigen and NLopt.
function(pma_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  file(RELATIVE_PATH folder ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
  if(NOT DEFINED PMA_LAYER_OF_${folder})
    message(FATAL_ERROR "pma::${name}: folder ${folder}/ is not in the layer table (cmake/layers.cmake)")
  endif()
  get_property(taken GLOBAL PROPERTY PMA_LIB_OF_FOLDER_${folder})
  if(taken)
    message(FATAL_ERROR "pma::${name}: folder ${folder}/ already makes pma::${taken}; one library per folder")
  endif()
  foreach(dep IN LISTS ARG_DEPS ARG_PRIVATE_DEPS)
    if(dep MATCHES "^pma::(.+)$")
      get_property(dep_folder GLOBAL PROPERTY PMA_FOLDER_OF_LIB_${CMAKE_MATCH_1})
      if(NOT dep_folder)
        message(FATAL_ERROR "pma::${name} (${folder}/) links ${dep}, which is not defined yet: folders are added "
                            "bottom layer first, so this is an upward or unknown edge")
      endif()
      pma_layer_allows(ok ${folder} ${dep_folder})
      if(NOT ok)
        list(GET PMA_LAYER_NAMES ${PMA_LAYER_OF_${folder}} from_layer)
        list(GET PMA_LAYER_NAMES ${PMA_LAYER_OF_${dep_folder}} to_layer)
        message(FATAL_ERROR "pma::${name} (${folder}/, ${from_layer}) may not link ${dep} (${dep_folder}/, "
                            "${to_layer}): not an edge of the layer table (cmake/layers.cmake)")
      endif()
    elseif(PMA_LAYER_OF_${folder} EQUAL 1 AND NOT dep IN_LIST PMA_CORE_EXTERNAL_LINKS)
      message(FATAL_ERROR "pma::${name} (${folder}/) is a pure core and may link only ${PMA_CORE_EXTERNAL_LINKS}, "
                          "not ${dep}")
    endif()
  endforeach()
  set_property(GLOBAL PROPERTY PMA_FOLDER_OF_LIB_${name} ${folder})
  set_property(GLOBAL PROPERTY PMA_LIB_OF_FOLDER_${folder} ${name})

  set(root ${PROJECT_BINARY_DIR}/include/${name})
  get_filename_component(parent ${root}/${folder} DIRECTORY)
  file(MAKE_DIRECTORY ${parent})
  file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR} ${root}/${folder} SYMBOLIC)

  add_library(pma_${name} ${ARG_SOURCES})
  add_library(pma::${name} ALIAS pma_${name})
  target_include_directories(pma_${name} PUBLIC $<BUILD_INTERFACE:${root}>)
  target_link_libraries(pma_${name} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS} $<BUILD_INTERFACE:pma_warnings>)
endfunction()

# Bottom layer first (pma_add_library refuses a link to a library not defined yet).
add_subdirectory(config)
add_subdirectory(process)
add_subdirectory(metrics)
add_subdirectory(plant/core)
add_subdirectory(reference)
add_subdirectory(controller/core)
add_subdirectory(disturb/core)
add_subdirectory(episode)
add_subdirectory(runtime)
add_subdirectory(optimizer/core)
add_subdirectory(scenario)
add_subdirectory(optimizer/tuning)
add_subdirectory(idl)
add_subdirectory(transport)
add_subdirectory(output)
add_subdirectory(optimizer/output)
add_subdirectory(web)
add_subdirectory(plant/node)
add_subdirectory(controller/node)
add_subdirectory(disturb/node)
add_subdirectory(monitor/node)
add_subdirectory(optimizer/node)
add_subdirectory(app)
include(cmake/install.cmake)

if(PMA_FUZZ AND NOT PMA_BUILD_TESTS)
  add_subdirectory(tests/fuzz)
endif()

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
