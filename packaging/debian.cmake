# SPDX-License-Identifier: MIT
# Debian packages of a build: `cpack -G DEB` in the build folder writes two packages,
# installed under /usr:
#   xplore      the xplore command, the first-party plugins (lib/xplore/plugins) with the
#               MuJoCo model files, and libxplore_sdk's shared library they all load
#   xplore-sdk  for plugin authors: the headers, the libxplore_sdk link, the static
#               libxplore_conformance (the GoogleTest suites) and the CMake package
# The install rules of sdk/, kernel/ and plugins/ name no component (a plain `cmake
# --install` installs everything), so each package here is a component that runs the
# install rules of the build folders it is made of into a staging folder and takes its
# files from there (packaging/stage_component.cmake); `cmake --install BUILD --component
# xplore` (or sdk) installs the same files as the package.
#
# Every build is portable (baseline x86-64, with the SDK's kernels chosen at run time), so
# the packages run on any x86-64 machine at its own vector width.

set(_xplore_runtime_lib "/lib[^/]*[.]so[.][0-9][^/]*$")  # libxplore_sdk.so.0.1(.0), not the .so link
set(_xplore_stage ${CMAKE_CURRENT_BINARY_DIR}/stage)
install(CODE "
  set(XPLORE_STAGE_COMPONENT xplore)
  set(XPLORE_STAGE_DIRS \"${CMAKE_BINARY_DIR}/kernel;${CMAKE_BINARY_DIR}/plugins\")
  set(XPLORE_STAGE_AREA \"${_xplore_stage}/xplore\")
  include(\"${CMAKE_CURRENT_LIST_DIR}/stage_component.cmake\")
  set(XPLORE_STAGE_DIRS \"${CMAKE_BINARY_DIR}/sdk\")
  set(XPLORE_STAGE_AREA \"${_xplore_stage}/xplore-sdk-runtime\")
  set(XPLORE_STAGE_KEEP \"${_xplore_runtime_lib}\")
  include(\"${CMAKE_CURRENT_LIST_DIR}/stage_component.cmake\")"
  COMPONENT xplore)
install(CODE "
  set(XPLORE_STAGE_COMPONENT sdk)
  set(XPLORE_STAGE_DIRS \"${CMAKE_BINARY_DIR}/sdk;${CMAKE_CURRENT_BINARY_DIR}\")
  set(XPLORE_STAGE_AREA \"${_xplore_stage}/sdk\")
  set(XPLORE_STAGE_DROP \"${_xplore_runtime_lib}\")
  include(\"${CMAKE_CURRENT_LIST_DIR}/stage_component.cmake\")"
  COMPONENT sdk)

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME xplore)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_VENDOR "Xplore")
set(CPACK_PACKAGE_CONTACT "Xplore maintainers <xplore@localhost>")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_COMPONENTS_ALL xplore sdk)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # xplore_0.1.0-1_amd64.deb, xplore-sdk_0.1.0-1_amd64.deb
set(CPACK_DEBIAN_PACKAGE_RELEASE 1)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
set(_xplore_deb_version "${PROJECT_VERSION}-${CPACK_DEBIAN_PACKAGE_RELEASE}")

set(CPACK_DEBIAN_XPLORE_PACKAGE_NAME xplore)
set(CPACK_DEBIAN_XPLORE_PACKAGE_SECTION science)
set(CPACK_COMPONENT_XPLORE_DESCRIPTION "exploration research platform for deep RL: kernel and first-party plugins
The xplore command (run, resume, sweep on this machine or as a Slurm job array,
check, plot, table, render) and the first-party plugins it loads from
/usr/lib/xplore/plugins: environments, learners and explorers (QXplore and its
baselines); `xplore plugins` lists them.")
# libc, libstdc++, MuJoCo, ... from the binaries themselves (dpkg-shlibdeps)
set(CPACK_DEBIAN_XPLORE_PACKAGE_SHLIBDEPS ON)
# the shlibs file: a package of a third-party plugin that links libxplore_sdk gets
# "xplore (>= VERSION)" from dpkg-shlibdeps
get_target_property(_xplore_soversion xplore_sdk SOVERSION)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/deb/shlibs "libxplore_sdk ${_xplore_soversion} xplore (>= ${PROJECT_VERSION})\n")
set(CPACK_DEBIAN_XPLORE_PACKAGE_CONTROL_EXTRA ${CMAKE_CURRENT_BINARY_DIR}/deb/shlibs)
# xplore plot draws with gnuplot; xplore render writes MP4 through ffmpeg and draws the
# MuJoCo scenes offscreen through EGL (Mesa, llvmpipe where there is no GPU); the gymnasium
# plugin loads libpython at run time (no link, so no shlibs entry) and needs NumPy
set(CPACK_DEBIAN_XPLORE_PACKAGE_RECOMMENDS "gnuplot-nox, ffmpeg, libegl1, libegl-mesa0, libgl1-mesa-dri")
set(CPACK_DEBIAN_XPLORE_PACKAGE_SUGGESTS "libpython3.11, python3-numpy")

set(CPACK_DEBIAN_SDK_PACKAGE_NAME xplore-sdk)
set(CPACK_DEBIAN_SDK_PACKAGE_SECTION libdevel)
set(CPACK_COMPONENT_SDK_DESCRIPTION "exploration research platform for deep RL: SDK for plugin authors
Headers, libxplore_sdk, libxplore_conformance (the GoogleTest suites every
component must pass) and the CMake package: find_package(xplore) gives
xplore_add_plugin() and xplore_add_conformance_tests().")
# the CMake package's targets name /usr/bin/xplore and the runtime library; the
# conformance library and xploreConfig.cmake need GoogleTest's static library and CMake
# package; building a plugin needs CMake and a C++20 compiler
set(CPACK_DEBIAN_SDK_PACKAGE_DEPENDS "xplore (= ${_xplore_deb_version}), libgtest-dev")
set(CPACK_DEBIAN_SDK_PACKAGE_RECOMMENDS "cmake (>= 3.25), g++ (>= 4:12)")

# read by cpack itself (cpack_project.cmake)
set(CPACK_PROJECT_CONFIG_FILE ${CMAKE_CURRENT_LIST_DIR}/cpack_project.cmake)

include(CPack)
