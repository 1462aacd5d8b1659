# Where `cmake --install` and the .deb put things (GNUInstallDirs), and how the program finds its shipped data from
# its own folder: PMA_DATA_FROM_BINDIR, compiled into process/shipped_data.cpp, is a relative path, so the binary
# carries no path of this machine and an installed tree may be moved. The build tree gets the same layout beside the
# built program (links into the source tree), so `build/app/pma` finds the scenarios the same way.
include(GNUInstallDirs)

set(PMA_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/pma)
set(PMA_INSTALL_DOCDIR ${CMAKE_INSTALL_DATAROOTDIR}/doc/pma)
set(PMA_INSTALL_INCLUDEDIR ${CMAKE_INSTALL_INCLUDEDIR}/pma)
set(PMA_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/pma)

# The shipped data folders, relative to the repository root and to the data folder alike.
set(PMA_SHIPPED_DATA scenarios profiles)

file(RELATIVE_PATH PMA_DATA_FROM_BINDIR ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_DATADIR}/pma)
if(IS_ABSOLUTE "${CMAKE_INSTALL_BINDIR}" OR IS_ABSOLUTE "${CMAKE_INSTALL_DATADIR}")
  message(WARNING "CMAKE_INSTALL_BINDIR or CMAKE_INSTALL_DATADIR is absolute: an installed pma finds its data only "
                  "while the tree stays where it was installed")
endif()

# The built program is build/app/pma; a link is made even for a folder that does not exist (yet), so that adding it
# to the repository needs no new configure.
get_filename_component(pma_build_data_dir ${PROJECT_BINARY_DIR}/app/${PMA_DATA_FROM_BINDIR} ABSOLUTE)
file(MAKE_DIRECTORY ${pma_build_data_dir})
foreach(data IN LISTS PMA_SHIPPED_DATA)
  if(NOT EXISTS ${pma_build_data_dir}/${data} AND NOT IS_SYMLINK ${pma_build_data_dir}/${data})
    file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${data} ${pma_build_data_dir}/${data} SYMBOLIC)
  endif()
endforeach()
