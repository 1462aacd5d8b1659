# cmake -DSCRATCH=<dir> -DBUILD_DIR=<build> -DSOURCE_DIR=<repo> -P deb.cmake: `cpack -G DEB` of the build into
# SCRATCH-deb; the packages hold what they should (dpkg-deb -c) and declare their Debian dependencies (dpkg-deb -I).
cmake_minimum_required(VERSION 3.25)
set(out ${SCRATCH}-deb)
file(REMOVE_RECURSE ${out})
execute_process(COMMAND cpack -G DEB --config ${BUILD_DIR}/CPackConfig.cmake -B ${out} RESULT_VARIABLE rc
                OUTPUT_VARIABLE log ERROR_VARIABLE log TIMEOUT 240)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cpack -G DEB: exit ${rc}:\n${log}")
endif()

# deb(<out-var> <package-glob> <dpkg-deb option>): the output of dpkg-deb on the one package matching the glob.
function(deb out glob option)
  file(GLOB files ${SCRATCH}-deb/${glob})
  list(LENGTH files n)
  if(NOT n EQUAL 1)
    message(FATAL_ERROR "expected one package ${glob} in ${SCRATCH}-deb, found ${n}: ${files}")
  endif()
  execute_process(COMMAND dpkg-deb ${option} ${files} RESULT_VARIABLE rc OUTPUT_VARIABLE text ERROR_VARIABLE text
                  TIMEOUT 60)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "dpkg-deb ${option} ${files}: exit ${rc}:\n${text}")
  endif()
  set(${out} "${text}" PARENT_SCOPE)
endfunction()

# expect(<text> <what> <regex>...): every regex matches somewhere in text.
function(expect text what)
  foreach(regex IN LISTS ARGN)
    if(NOT text MATCHES "${regex}")
      message(FATAL_ERROR "${what}: nothing matches '${regex}' in:\n${text}")
    endif()
  endforeach()
endfunction()

deb(contents "pma_*.deb" -c)
set(expected " \\./usr/bin/pma\n" " \\./usr/share/pma/scenarios/03_pma_reference_1\\.yaml\n"
             " \\./usr/share/pma/scenarios/campaigns/paper_tuning\\.yaml\n" " \\./usr/share/doc/pma/README\\.md\n"
             " \\./usr/share/doc/pma/docs/dds\\.md\n")
if(IS_DIRECTORY ${SOURCE_DIR}/profiles)
  list(APPEND expected " \\./usr/share/pma/profiles/")
endif()
expect("${contents}" "pma .deb contents" ${expected})
if(contents MATCHES "\\.a\n|/include/")
  message(FATAL_ERROR "the pma .deb holds development files:\n${contents}")
endif()
deb(info "pma_*.deb" -I)
expect("${info}" "pma .deb control" " Package: pma\n" " Depends: [^\n]*libfastrtps" " Depends: [^\n]*gnuplot")

deb(dev_contents "pma-dev_*.deb" -c)
expect("${dev_contents}" "pma-dev .deb contents" " \\./usr/lib/[^ \n]*libpma_plant\\.a\n"
       " \\./usr/include/pma/plant/core/ds_plant\\.hpp\n" " \\./usr/lib/[^ \n]*cmake/pma/pmaConfig\\.cmake\n")
deb(dev_info "pma-dev_*.deb" -I)
expect("${dev_info}" "pma-dev .deb control" " Package: pma-dev\n" " Depends: [^\n]*libeigen3-dev")

file(REMOVE_RECURSE ${out})
