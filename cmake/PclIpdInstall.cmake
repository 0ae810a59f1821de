# Installs the library, headers and apps, and exports a relocatable CMake package
# (find_package(pcl_ipd) -> pcl_ipd::pcl_ipd) plus a pkg-config file.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(PCL_IPD_CMAKE_DIR "${CMAKE_INSTALL_LIBDIR}/cmake/pcl_ipd")

install(TARGETS pcl_ipd EXPORT pcl_ipdTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/pcl_ipd DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT pcl_ipdTargets NAMESPACE pcl_ipd:: DESTINATION ${PCL_IPD_CMAKE_DIR})

configure_package_config_file(cmake/pcl_ipdConfig.cmake.in
  "${CMAKE_CURRENT_BINARY_DIR}/pcl_ipdConfig.cmake"
  INSTALL_DESTINATION ${PCL_IPD_CMAKE_DIR})
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/pcl_ipdConfigVersion.cmake"
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/pcl_ipdConfig.cmake"
              "${CMAKE_CURRENT_BINARY_DIR}/pcl_ipdConfigVersion.cmake"
        DESTINATION ${PCL_IPD_CMAKE_DIR})

configure_file(cmake/pcl_ipd.pc.in "${CMAKE_CURRENT_BINARY_DIR}/pcl_ipd.pc" @ONLY)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/pcl_ipd.pc"
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
