# The layers of the project and the edges allowed between its folders: the one table that pma_add_library checks
# every library's links against at configure time, and that check_layers.cmake checks every #include against
# (ctest: layering). A folder may use a folder of a lower layer, or one of its own layer that its row lists.
#
#   layer 0  ground        config/ process/                              strict YAML and CSV reading, child processes
#   layer 1  core          metrics/ plant/core/ reference/ controller/core/ disturb/core/ episode/ runtime/
#                          optimizer/core/
#                          the laws, the plant, the metrics, the in-process episode, the run cores the participants
#                          wire to DDS (runtime/): standard library, Eigen and NLopt only
#   layer 2  composition   scenario/ optimizer/tuning/                   scenario files into cores, tuning objective
#   layer 3  adapters      idl/ transport/ output/ optimizer/output/ web/
#                          DDS, run files and plots, campaign store, the monitor's web view
#   layer 4  participants  plant/node/ controller/node/ disturb/node/ monitor/node/ optimizer/node/
#   layer 5  program       app/                                          the pma command line

set(PMA_LAYER_NAMES ground core composition adapters participants program)

# folder           layer  same-layer folders it may use
set(PMA_LAYER_TABLE
  "config           0"
  "process          0"
  "metrics          1"
  "plant/core       1"
  "reference        1  plant/core"
  "controller/core  1  plant/core"
  "disturb/core     1"
  "episode          1  metrics plant/core controller/core disturb/core"
  "runtime          1  metrics plant/core controller/core disturb/core episode"
  "optimizer/core   1"
  "scenario         2"
  "optimizer/tuning 2  scenario"
  "idl              3"
  "transport        3  idl"
  "output           3"
  "optimizer/output 3  output"
  "web              3  optimizer/output"
  "plant/node       4"
  "controller/node  4"
  "disturb/node     4"
  "monitor/node     4"
  "optimizer/node   4"
  "app              5")

# External libraries a core (layer 1) may link: nothing with I/O, DDS, parsing or logging.
set(PMA_CORE_EXTERNAL_LINKS Eigen3::Eigen NLopt::nlopt_cxx)

foreach(row IN LISTS PMA_LAYER_TABLE)
  string(REGEX REPLACE " +" ";" fields "${row}")
  list(POP_FRONT fields folder layer)
  set(PMA_LAYER_OF_${folder} ${layer})
  set(PMA_LATERAL_OF_${folder} ${fields})
  list(APPEND PMA_LAYER_FOLDERS ${folder})
endforeach()

# pma_layer_allows(<result> <from-folder> <to-folder>): TRUE when code in <from> may use <to>.
function(pma_layer_allows result from to)
  set(ok FALSE)
  if(from STREQUAL to)
    set(ok TRUE)
  elseif(DEFINED PMA_LAYER_OF_${from} AND DEFINED PMA_LAYER_OF_${to})
    if(PMA_LAYER_OF_${to} LESS PMA_LAYER_OF_${from})
      set(ok TRUE)
    elseif(PMA_LAYER_OF_${to} EQUAL PMA_LAYER_OF_${from} AND to IN_LIST PMA_LATERAL_OF_${from})
      set(ok TRUE)
    endif()
  endif()
  set(${result} ${ok} PARENT_SCOPE)
endfunction()

# pma_folder_of(<result> <path>): the table's folder that holds <path> (relative to the repository root), the
# longest matching one; empty when none does.
function(pma_folder_of result path)
  set(best "")
  foreach(folder IN LISTS PMA_LAYER_FOLDERS)
    string(LENGTH "${folder}" n)
    string(LENGTH "${best}" m)
    if(path MATCHES "^${folder}/" AND n GREATER m)
      set(best ${folder})
    endif()
  endforeach()
  set(${result} "${best}" PARENT_SCOPE)
endfunction()
