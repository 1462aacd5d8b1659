# cmake -DSCRATCH=<dir> -DBUILD_DIR=<build> -P prefix.cmake: installs the build into SCRATCH/prefix (a fresh one).
cmake_minimum_required(VERSION 3.25)
file(REMOVE_RECURSE ${SCRATCH})
file(MAKE_DIRECTORY ${SCRATCH})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${SCRATCH}/prefix
                RESULT_VARIABLE rc OUTPUT_FILE ${SCRATCH}/install.log ERROR_FILE ${SCRATCH}/install.log TIMEOUT 100)
if(NOT rc EQUAL 0)
  file(READ ${SCRATCH}/install.log log)
  message(FATAL_ERROR "cmake --install failed (${rc}):\n${log}")
endif()
