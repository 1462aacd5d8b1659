# Every IDL type is generated at build time by fastddsgen into ONE library, pma::idl, so it compiles once.
set(PMA_IDL_FILES pma.idl)
set(gen_dir ${CMAKE_CURRENT_BINARY_DIR}/generated/idl)

set(gen_sources)
foreach(idl ${PMA_IDL_FILES})
  get_filename_component(stem ${idl} NAME_WE)
  set(outs ${gen_dir}/${stem}.h ${gen_dir}/${stem}.cxx ${gen_dir}/${stem}PubSubTypes.h ${gen_dir}/${stem}PubSubTypes.cxx)
  add_custom_command(
    OUTPUT ${outs}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${gen_dir}
    # -replace: without it stale files survive and fastddsgen still exits 0 (measured with Fast DDS 2.9.1; docs/dds.md).
    COMMAND fastddsgen -replace -cs -d ${gen_dir} ${CMAKE_CURRENT_SOURCE_DIR}/${idl}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${idl}
    COMMENT "fastddsgen ${idl}"
    VERBATIM)
  list(APPEND gen_sources ${gen_dir}/${stem}.cxx ${gen_dir}/${stem}PubSubTypes.cxx)
endforeach()

add_library(pma_idl ${gen_sources})
add_library(pma::idl ALIAS pma_idl)
# Consumers include "idl/pma.h"; generated code includes its siblings by bare name.
target_include_directories(pma_idl PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated ${gen_dir})
target_link_libraries(pma_idl PUBLIC fastcdr fastrtps)
# The generated types sit in the adapters layer of the layer table (cmake/layers.cmake).
set_property(GLOBAL PROPERTY PMA_FOLDER_OF_LIB_idl idl)
set_property(GLOBAL PROPERTY PMA_LIB_OF_FOLDER_idl idl)
