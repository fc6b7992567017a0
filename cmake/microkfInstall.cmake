# Install rules: headers, the exported target, a CMake package config with a version file, and a
# pkg-config file, so that find_package(microkf CONFIG) and pkg-config --cflags microkf both work.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

install(TARGETS microkf EXPORT microkfTargets)
install(DIRECTORY "${PROJECT_SOURCE_DIR}/include/microkf"
  DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}"
  FILES_MATCHING PATTERN "*.hpp")

set(MICROKF_CMAKE_DIR "${CMAKE_INSTALL_DATADIR}/cmake/microkf")
install(EXPORT microkfTargets
  NAMESPACE microkf::
  DESTINATION "${MICROKF_CMAKE_DIR}")

configure_package_config_file(
  "${PROJECT_SOURCE_DIR}/cmake/microkfConfig.cmake.in"
  "${PROJECT_BINARY_DIR}/microkfConfig.cmake"
  INSTALL_DESTINATION "${MICROKF_CMAKE_DIR}")
# A header-only library has no ABI: the same version file serves every architecture.
write_basic_package_version_file(
  "${PROJECT_BINARY_DIR}/microkfConfigVersion.cmake"
  COMPATIBILITY SameMinorVersion
  ARCH_INDEPENDENT)
install(FILES
  "${PROJECT_BINARY_DIR}/microkfConfig.cmake"
  "${PROJECT_BINARY_DIR}/microkfConfigVersion.cmake"
  DESTINATION "${MICROKF_CMAKE_DIR}")

configure_file("${PROJECT_SOURCE_DIR}/cmake/microkf.pc.in" "${PROJECT_BINARY_DIR}/microkf.pc" @ONLY)
install(FILES "${PROJECT_BINARY_DIR}/microkf.pc" DESTINATION "${CMAKE_INSTALL_DATADIR}/pkgconfig")
