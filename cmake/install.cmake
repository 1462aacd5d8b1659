# Install rules, the exported CMake package and the Debian package; nothing here adds a build step.
# Two components: `runtime` (the pma program, the shipped scenarios and profiles, the documentation: the .deb
# `pma`) and `development` (the pure cores as static libraries with their headers and `find_package(pma)`: the
# .deb `pma-dev`). Layout: cmake/install_layout.cmake.
include(CMakePackageConfigHelpers)

install(TARGETS pma RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/scenarios/ DESTINATION ${PMA_INSTALL_DATADIR}/scenarios COMPONENT runtime)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/profiles/ DESTINATION ${PMA_INSTALL_DATADIR}/profiles COMPONENT runtime
        OPTIONAL)
# README beside docs/, as in the repository, so that its links work.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${PMA_INSTALL_DOCDIR}/docs COMPONENT runtime)
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${PMA_INSTALL_DOCDIR} COMPONENT runtime)

# The pure cores (layer 1 of cmake/layers.cmake): they link only each other, Eigen and NLopt, so they are usable
# outside this project. Their headers keep their paths ("plant/core/ds_plant.hpp") under include/pma/.
foreach(folder IN LISTS PMA_LAYER_FOLDERS)
  if(NOT PMA_LAYER_OF_${folder} EQUAL 1)
    continue()
  endif()
  get_property(lib GLOBAL PROPERTY PMA_LIB_OF_FOLDER_${folder})
  set_target_properties(pma_${lib} PROPERTIES EXPORT_NAME ${lib})
  target_include_directories(pma_${lib} PUBLIC $<INSTALL_INTERFACE:${PMA_INSTALL_INCLUDEDIR}>)
  target_compile_features(pma_${lib} PUBLIC cxx_std_20)
  install(TARGETS pma_${lib} EXPORT pmaTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT development)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${folder}/ DESTINATION ${PMA_INSTALL_INCLUDEDIR}/${folder}
          COMPONENT development FILES_MATCHING PATTERN "*.hpp")
endforeach()

install(EXPORT pmaTargets NAMESPACE pma:: DESTINATION ${PMA_INSTALL_CMAKEDIR} COMPONENT development)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/pmaConfig.cmake.in ${PROJECT_BINARY_DIR}/pmaConfig.cmake
                              INSTALL_DESTINATION ${PMA_INSTALL_CMAKEDIR})
# 0.x: a minor version may change the cores' interfaces.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/pmaConfigVersion.cmake VERSION ${PROJECT_VERSION}
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/pmaConfig.cmake ${PROJECT_BINARY_DIR}/pmaConfigVersion.cmake
        DESTINATION ${PMA_INSTALL_CMAKEDIR} COMPONENT development)

# `cpack -G DEB` in the build folder: build/pma_<version>_<arch>.deb and build/pma-dev_<version>_<arch>.deb.
set(CPACK_PACKAGE_NAME pma)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "PMA reaching-motion controller service over Fast DDS")
set(CPACK_PACKAGE_CONTACT "pma maintainers <pma@invalid>")
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL runtime development)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_NAME pma)
# The shared libraries the program links (Fast DDS, yaml-cpp, SQLite, ...) come from dpkg-shlibdeps; gnuplot makes
# the plots a run writes unless --no-plots; chart.js is served by the monitor's web view only.
set(CPACK_DEBIAN_RUNTIME_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_DEPENDS "gnuplot-nox | gnuplot")
set(CPACK_DEBIAN_RUNTIME_PACKAGE_RECOMMENDS "libjs-chart.js")
set(CPACK_DEBIAN_DEVELOPMENT_PACKAGE_NAME pma-dev)
set(CPACK_DEBIAN_DEVELOPMENT_PACKAGE_SECTION libdevel)
set(CPACK_DEBIAN_DEVELOPMENT_PACKAGE_DEPENDS "libeigen3-dev (>= 3.4), libnlopt-cxx-dev")
set(CPACK_COMPONENT_RUNTIME_DESCRIPTION
    "The pma program (plant, controller, disturbance injector, monitor, optimizer and workers as Fast DDS\n\
participants), the shipped scenarios, campaigns and Fast DDS profiles, and the documentation.")
set(CPACK_COMPONENT_DEVELOPMENT_DESCRIPTION
    "The pure cores of pma (plant, controllers, metrics, episode, runtime, optimizer) as static libraries with\n\
their headers and the CMake package: find_package(pma).")
include(CPack)
