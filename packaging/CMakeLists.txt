# SPDX-License-Identifier: MIT
# The installed CMake package: find_package(xplore) gives xplore::sdk, xplore::conformance,
# xplore::xplore, xplore_add_plugin() and xplore_add_conformance_tests().
include(CMakePackageConfigHelpers)

install(EXPORT xploreTargets NAMESPACE xplore:: DESTINATION ${XPLORE_CMAKE_INSTALL_DIR})
configure_package_config_file(xploreConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/xploreConfig.cmake
  INSTALL_DESTINATION ${XPLORE_CMAKE_INSTALL_DIR}
  PATH_VARS XPLORE_PLUGIN_INSTALL_DIR)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/xploreConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES
  ${CMAKE_CURRENT_BINARY_DIR}/xploreConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/xploreConfigVersion.cmake
  ${PROJECT_SOURCE_DIR}/sdk/cmake/XploreHelpers.cmake
  DESTINATION ${XPLORE_CMAKE_INSTALL_DIR})

# Debian packages, from the build folder: `cpack -G DEB` (see packaging/debian.cmake).
include(${CMAKE_CURRENT_SOURCE_DIR}/debian.cmake)
