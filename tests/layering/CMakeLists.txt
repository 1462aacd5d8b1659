# The layering check on the repository itself, and on a small tree with two planted violations (a core that
# includes the DDS layer, a core that includes <fstream>) and one allowed downward include, which it must report
# exactly.
add_test(NAME layering
  COMMAND ${CMAKE_COMMAND} -DPMA_SOURCE_DIR=${PROJECT_SOURCE_DIR} -P ${PROJECT_SOURCE_DIR}/cmake/check_layers.cmake)
add_test(NAME layering_refuses_upward_edges
  COMMAND ${CMAKE_COMMAND} -DPMA_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/upward_tree
          -P ${PROJECT_SOURCE_DIR}/cmake/check_layers.cmake)
set_tests_properties(layering_refuses_upward_edges PROPERTIES WILL_FAIL TRUE)
add_test(NAME layering_names_each_violation
  COMMAND ${CMAKE_COMMAND} -DPMA_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/upward_tree
          -P ${PROJECT_SOURCE_DIR}/cmake/check_layers.cmake)
set_tests_properties(layering_names_each_violation PROPERTIES PASS_REGULAR_EXPRESSION
  "plant/core/model.cpp: plant/core/ \\(core\\) may not include transport/dds_node.hpp \\(transport/, adapters\\).*controller/core/law.cpp: controller/core/ is a pure core and may not include <fstream>.*layering: 2 include")

# Every C++ file as clang-format makes it with the repository's .clang-format.
add_test(NAME format
  COMMAND ${CMAKE_COMMAND} -DPMA_SOURCE_DIR=${PROJECT_SOURCE_DIR} -P ${PROJECT_SOURCE_DIR}/cmake/check_format.cmake)
