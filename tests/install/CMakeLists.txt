# The installed tree: `cmake --install` into a temporary prefix outside the source tree (fixture install_prefix),
# then the installed program run from a folder outside both trees (install_run: `pma simulate --all` and `pma run`
# in lockstep on DDS domain 77, shared memory), an outside project built against it with find_package(pma)
# (install_find_package), and the .deb made by cpack (install_deb). Every step is bounded by a timeout.
if(DEFINED ENV{TMPDIR} AND IS_DIRECTORY "$ENV{TMPDIR}")
  set(pma_tmp "$ENV{TMPDIR}")
else()
  set(pma_tmp /tmp)
endif()
# One scratch folder per build tree, so that worktrees built side by side never share one.
string(MD5 pma_build_hash "${PROJECT_BINARY_DIR}")
string(SUBSTRING "${pma_build_hash}" 0 10 pma_build_hash)
set(pma_install_scratch ${pma_tmp}/pma-install-test-${pma_build_hash})
set(pma_install_args -DSCRATCH=${pma_install_scratch} -DBUILD_DIR=${PROJECT_BINARY_DIR}
                     -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBUILT_PMA=$<TARGET_FILE:pma>)

add_test(NAME install_prefix COMMAND ${CMAKE_COMMAND} ${pma_install_args} -P ${CMAKE_CURRENT_SOURCE_DIR}/prefix.cmake)
add_test(NAME install_run COMMAND ${CMAKE_COMMAND} ${pma_install_args} -P ${CMAKE_CURRENT_SOURCE_DIR}/run.cmake)
add_test(NAME install_find_package
         COMMAND ${CMAKE_COMMAND} ${pma_install_args} -DGENERATOR=${CMAKE_GENERATOR}
                 -DCXX_COMPILER=${CMAKE_CXX_COMPILER} -P ${CMAKE_CURRENT_SOURCE_DIR}/find_package.cmake)
add_test(NAME install_cleanup COMMAND ${CMAKE_COMMAND} -E rm -rf ${pma_install_scratch})
set_tests_properties(install_prefix PROPERTIES FIXTURES_SETUP pma_installed TIMEOUT 120)
set_tests_properties(install_run install_find_package PROPERTIES FIXTURES_REQUIRED pma_installed TIMEOUT 300)
set_tests_properties(install_cleanup PROPERTIES FIXTURES_CLEANUP pma_installed)
# The run starts DDS participants: never beside another test on the 2 cores (as tests/system).
set_tests_properties(install_run PROPERTIES RUN_SERIAL TRUE)

add_test(NAME install_deb COMMAND ${CMAKE_COMMAND} ${pma_install_args} -P ${CMAKE_CURRENT_SOURCE_DIR}/deb.cmake)
set_tests_properties(install_deb PROPERTIES TIMEOUT 300)
