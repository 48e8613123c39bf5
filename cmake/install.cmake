# Installation: cmake --install build --prefix P gives
#   P/bin/aqueous
#   P/include/aqueous/<layer>/*.hpp           (fullorder layers and rom/, as included in the source)
#   P/lib/libaqueous_{fullorder,rom,reproduce}.a, P/lib/libaqueous_kernels_v3.so (x86-64 only)
#   P/lib/cmake/aqueous/aqueousConfig.cmake   (find_package(aqueous): aqueous::fullorder, aqueous::rom, aqueous::reproduce)
#   P/share/aqueous/data/                     (scenarios, literature data: scenario::data_dir())
#   P/share/aqueous/scripts/figures.py        (the figures of an output folder; aqueous explore calls it)
#   P/lib/python3/dist-packages/aqueous*.so   (the Python module, if built; PYTHONPATH or Debian's path)
include(CMakePackageConfigHelpers)
set(AQUEOUS_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/aqueous)
set(AQUEOUS_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/aqueous/data)

install(TARGETS aqueous_fullorder aqueous_rom aqueous_reproduce EXPORT aqueousTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# the x86-64-v3 dense kernels (fullorder/la/dense_kernels.hpp), a shared library the others load
if(TARGET aqueous_kernels_v3)
  install(TARGETS aqueous_kernels_v3 EXPORT aqueousTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  set_target_properties(aqueous PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
  if(TARGET aqueous_python)
    set_target_properties(aqueous_python PROPERTIES INSTALL_RPATH "$ORIGIN/../..")
  endif()
endif()
install(TARGETS aqueous RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
foreach(layer common mesh fem la time io physics particles scenario eye)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/fullorder/${layer}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/aqueous/${layer}
          FILES_MATCHING PATTERN "*.hpp")
endforeach()
install(DIRECTORY ${PROJECT_SOURCE_DIR}/rom/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/aqueous/rom
        FILES_MATCHING PATTERN "*.hpp")
install(DIRECTORY ${PROJECT_SOURCE_DIR}/reproduce/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/aqueous/reproduce
        FILES_MATCHING PATTERN "*.hpp")
install(DIRECTORY ${PROJECT_SOURCE_DIR}/data/ DESTINATION ${AQUEOUS_INSTALL_DATADIR})
install(PROGRAMS ${PROJECT_SOURCE_DIR}/scripts/figures.py DESTINATION ${CMAKE_INSTALL_DATADIR}/aqueous/scripts)
if(TARGET aqueous_python)
  install(TARGETS aqueous_python LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/python3/dist-packages)
endif()

install(EXPORT aqueousTargets NAMESPACE aqueous:: DESTINATION ${AQUEOUS_INSTALL_CMAKEDIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/aqueousConfig.cmake.in
  ${PROJECT_BINARY_DIR}/aqueousConfig.cmake INSTALL_DESTINATION ${AQUEOUS_INSTALL_CMAKEDIR}
  PATH_VARS AQUEOUS_INSTALL_DATADIR CMAKE_INSTALL_BINDIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/aqueousConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/aqueousConfig.cmake ${PROJECT_BINARY_DIR}/aqueousConfigVersion.cmake
              ${PROJECT_SOURCE_DIR}/cmake/aqueousDependencies.cmake
        DESTINATION ${AQUEOUS_INSTALL_CMAKEDIR})
