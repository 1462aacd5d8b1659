# cmake -DPMA_SOURCE_DIR=<repo> -P cmake/check_format.cmake
# Fails when a C++ source of the repository differs from what clang-format makes of it with the repository's
# .clang-format, naming each such file; `clang-format -i FILE` fixes one.
cmake_minimum_required(VERSION 3.25)
if(NOT PMA_SOURCE_DIR)
  get_filename_component(PMA_SOURCE_DIR "${CMAKE_CURRENT_LIST_DIR}/.." ABSOLUTE)
endif()
find_program(CLANG_FORMAT NAMES clang-format clang-format-14 REQUIRED)

file(GLOB_RECURSE sources RELATIVE ${PMA_SOURCE_DIR} ${PMA_SOURCE_DIR}/*.cpp ${PMA_SOURCE_DIR}/*.hpp)
list(FILTER sources EXCLUDE REGEX "^(build[^/]*|out)/")
# One clang-format for every file; it names each file that differs in its diagnostics ("FILE:LINE:COL: error: ...").
execute_process(COMMAND ${CLANG_FORMAT} --style=file --dry-run --Werror ${sources}
                WORKING_DIRECTORY ${PMA_SOURCE_DIR} RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE diagnostics)
set(bad "")
if(NOT rc EQUAL 0)
  string(REGEX MATCHALL "[^\n:]+\.[ch]pp:[0-9]+:[0-9]+: error" hits "${diagnostics}")
  foreach(hit IN LISTS hits)
    string(REGEX REPLACE ":[0-9]+:[0-9]+: error$" "" file "${hit}")
    list(APPEND bad ${file})
  endforeach()
  list(REMOVE_DUPLICATES bad)
  if(NOT bad)
    message(FATAL_ERROR "format: clang-format failed:\n${diagnostics}")
  endif()
endif()
list(LENGTH sources n)
if(bad)
  list(LENGTH bad m)
  list(JOIN bad "\n  " listed)
  message(FATAL_ERROR "format: ${m} of ${n} files differ from clang-format (.clang-format); run clang-format -i on:\n  ${listed}")
endif()
message(STATUS "format: ${n} files as clang-format makes them")
