# cmake -DSCRATCH=<dir> -DSOURCE_DIR=<repo> -DBUILT_PMA=<build/app/pma> -P run.cmake, after prefix.cmake installed
# into SCRATCH/prefix: the installed binary holds no path of the source (or build) tree, and, run from a folder
# outside both, finds its shipped scenarios: `pma simulate --all` gives the in-tree ISE of every scenario, and the
# default `pma run` (lockstep, DDS domain 77, shared memory) that of 03_pma_reference_1, from the shipped file.
cmake_minimum_required(VERSION 3.25)
set(prefix ${SCRATCH}/prefix)
set(work ${SCRATCH}/work)
file(REMOVE_RECURSE ${work})
file(MAKE_DIRECTORY ${work})
# Nothing from the environment may point the run at a profile or at the source tree.
unset(ENV{FASTRTPS_DEFAULT_PROFILES_FILE})
set(ENV{SKIP_DEFAULT_XML_FILE} 1)

# pma(<name> <timeout> args...): runs a program in the work folder, its output in <name>.log; fails unless exit 0.
function(pma name timeout)
  execute_process(COMMAND ${ARGN} WORKING_DIRECTORY ${work} RESULT_VARIABLE rc OUTPUT_FILE ${work}/${name}.log
                  ERROR_FILE ${work}/${name}.log TIMEOUT ${timeout})
  if(NOT rc EQUAL 0)
    file(READ ${work}/${name}.log log)
    message(FATAL_ERROR "${name}: exit ${rc}, expected 0:\n${log}")
  endif()
endfunction()

# json_value(<out-var> <summary.json> <keys>...): one value of a summary, as its JSON text.
function(json_value out file)
  file(READ ${file} text)
  string(JSON value GET "${text}" ${ARGN})
  set(${out} "${value}" PARENT_SCOPE)
endfunction()

# 1. No source path compiled in: the build tree is inside the source tree, so this covers both.
string(REGEX REPLACE "([][+.*()^$?|\\\\])" "\\\\\\1" source_regex "${SOURCE_DIR}")
file(STRINGS ${prefix}/bin/pma source_paths REGEX "${source_regex}")
if(source_paths)
  message(FATAL_ERROR "the installed pma holds the source path ${SOURCE_DIR}:\n${source_paths}")
endif()
file(STRINGS ${prefix}/bin/pma shipped_name REGEX "scenarios/03_pma_reference_1\\.yaml")
if(NOT shipped_name)
  message(FATAL_ERROR "reading the installed pma found not even the shipped scenario's name: the check above is void")
endif()
if(NOT EXISTS ${prefix}/share/pma/scenarios/campaigns/paper_tuning.yaml OR NOT EXISTS ${prefix}/share/doc/pma/README.md
   OR NOT EXISTS ${prefix}/share/doc/pma/docs/math.md)
  message(FATAL_ERROR "the scenarios, campaigns or docs are missing from ${prefix}/share")
endif()

# 2. Every shipped scenario, in-process, installed and in-tree: the same ISE, bit for bit.
pma(simulate_installed 200 ${prefix}/bin/pma simulate --all --no-plots -q --out ${work}/installed)
pma(simulate_tree 200 ${BUILT_PMA} simulate --all --scenario-dir ${SOURCE_DIR}/scenarios --no-plots -q
    --out ${work}/tree)
file(GLOB scenarios RELATIVE ${SOURCE_DIR}/scenarios ${SOURCE_DIR}/scenarios/*.yaml)
list(LENGTH scenarios n)
if(n LESS 7)
  message(FATAL_ERROR "expected the 7 shipped scenarios or more in ${SOURCE_DIR}/scenarios, found ${n}")
endif()
foreach(file IN LISTS scenarios)
  string(REGEX REPLACE "\\.yaml$" "" name ${file})
  foreach(part trajectory.csv summary.json)
    if(NOT EXISTS ${work}/installed/${name}/${part})
      message(FATAL_ERROR "the installed pma simulate --all wrote no ${name}/${part}")
    endif()
  endforeach()
  json_value(installed ${work}/installed/${name}/summary.json metrics ise)
  json_value(tree ${work}/tree/${name}/summary.json metrics ise)
  if(NOT installed STREQUAL tree)
    message(FATAL_ERROR "${name}: ISE ${installed} installed, ${tree} in the tree")
  endif()
endforeach()

# 3. The default run over DDS: the shipped 03_pma_reference_1.yaml (its description, not the built-in defaults'),
# lockstep, so its ISE is the in-process one bit for bit.
pma(run_installed 200 ${prefix}/bin/pma run --domain 77 --no-plots --out ${work}/dds)
set(run ${work}/dds/03_pma_reference_1)
if(NOT EXISTS ${run}/trajectory.csv)
  message(FATAL_ERROR "pma run wrote no ${run}/trajectory.csv")
endif()
json_value(status ${run}/summary.json status)
json_value(description ${run}/summary.json config description)
json_value(run_ise ${run}/summary.json metrics ise)
json_value(simulate_ise ${work}/installed/03_pma_reference_1/summary.json metrics ise)
file(STRINGS ${SOURCE_DIR}/scenarios/03_pma_reference_1.yaml shipped_description REGEX "^description: ")
string(REGEX REPLACE "^description: " "" shipped_description "${shipped_description}")
if(NOT status STREQUAL "ok" OR NOT description STREQUAL shipped_description OR NOT run_ise STREQUAL simulate_ise)
  message(FATAL_ERROR "pma run: status '${status}' (expected ok), description '${description}' (expected "
                      "'${shipped_description}'), ISE ${run_ise} (expected ${simulate_ise}, the in-process one)")
endif()
message(STATUS "installed pma: ${n} scenarios as in the tree; pma run ISE ${run_ise}")
