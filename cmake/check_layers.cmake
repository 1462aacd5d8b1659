# cmake -DPMA_SOURCE_DIR=<repo> -P cmake/check_layers.cmake
# Checks every #include of every source file in the layer table's folders against the table (cmake/layers.cmake):
# a quoted include of a project header must be an allowed edge, and a pure core (layer 1) may include only the
# standard library (without its I/O headers), Eigen and NLopt. Prints every offending include with its file and
# fails when there is one.
cmake_minimum_required(VERSION 3.25)
if(NOT PMA_SOURCE_DIR)
  get_filename_component(PMA_SOURCE_DIR "${CMAKE_CURRENT_LIST_DIR}/.." ABSOLUTE)
endif()
get_filename_component(PMA_SOURCE_DIR "${PMA_SOURCE_DIR}" ABSOLUTE)
include(${CMAKE_CURRENT_LIST_DIR}/layers.cmake)

# Angle-bracket headers a core may include besides the standard library's (whose names have no '/' and no '.').
set(core_external_regex "^(Eigen/|unsupported/Eigen/|nlopt\\.hpp$)")
# Standard headers that do I/O: not in a core.
set(core_forbidden_std iostream fstream cstdio)

set(errors 0)
set(checked 0)
foreach(folder IN LISTS PMA_LAYER_FOLDERS)
  if(folder STREQUAL "idl")
    continue()  # generated at build time
  endif()
  file(GLOB_RECURSE sources RELATIVE ${PMA_SOURCE_DIR} ${PMA_SOURCE_DIR}/${folder}/*.hpp ${PMA_SOURCE_DIR}/${folder}/*.cpp)
  foreach(source IN LISTS sources)
    pma_folder_of(owner ${source})
    if(NOT owner STREQUAL folder)
      continue()  # a sub-folder with its own row
    endif()
    math(EXPR checked "${checked} + 1")
    # Only the include lines: a whole source read as a CMake list breaks at unbalanced brackets.
    file(STRINGS ${PMA_SOURCE_DIR}/${source} lines REGEX "^[ \t]*#[ \t]*include")
    foreach(line IN LISTS lines)
      if(line MATCHES "^[ \t]*#[ \t]*include[ \t]*\"([^\"]+)\"")
        set(target ${CMAKE_MATCH_1})
        pma_folder_of(to ${target})
        if(to STREQUAL "")
          message("${source}: #include \"${target}\": not a header of a folder in the layer table")
          math(EXPR errors "${errors} + 1")
        else()
          pma_layer_allows(ok ${folder} ${to})
          if(NOT ok)
            list(GET PMA_LAYER_NAMES ${PMA_LAYER_OF_${folder}} from_layer)
            list(GET PMA_LAYER_NAMES ${PMA_LAYER_OF_${to}} to_layer)
            message("${source}: ${folder}/ (${from_layer}) may not include ${target} (${to}/, ${to_layer})")
            math(EXPR errors "${errors} + 1")
          endif()
        endif()
      elseif(PMA_LAYER_OF_${folder} EQUAL 1 AND line MATCHES "^[ \t]*#[ \t]*include[ \t]*<([^>]+)>")
        set(header ${CMAKE_MATCH_1})
        if(header IN_LIST core_forbidden_std OR (header MATCHES "[/.]" AND NOT header MATCHES "${core_external_regex}"))
          message("${source}: ${folder}/ is a pure core and may not include <${header}>")
          math(EXPR errors "${errors} + 1")
        endif()
      endif()
    endforeach()
  endforeach()
endforeach()

if(errors GREATER 0)
  message(FATAL_ERROR "layering: ${errors} include(s) against the layer table (cmake/layers.cmake)")
endif()
message(STATUS "layering: ${checked} files, every include an allowed edge")
