# SPDX-License-Identifier: MIT
# The kernel: plugin loader, manifests, trainer loop and the `xplore` command.
add_library(xplore_kernel STATIC
  src/check.cc
  src/components.cc
  src/experiment.cc
  src/guarded.cc
  src/image_files.cc
  src/loader.cc
  src/manifest.cc
  src/plot.cc
  src/provenance.cc
  ${CMAKE_CURRENT_BINARY_DIR}/build_info.cc
  src/render.cc
  src/value_trace.cc
  src/report.cc
  src/run_reader.cc
  src/run_store.cc
  src/sha256.cc
  src/subprocess.cc
  src/suggest.cc
  src/sweep.cc
  src/sweep_runner.cc
  src/tensorboard.cc
  src/trainer.cc
  src/video_writer.cc
)
target_include_directories(xplore_kernel PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
# the commit the build comes from, looked up at every build (rewritten only when it changes)
add_custom_target(xplore_build_info
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/build_info.cc
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/write_build_info.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/build_info.cc
  COMMENT "Looking up the commit")
add_dependencies(xplore_kernel xplore_build_info)
target_compile_definitions(xplore_kernel PUBLIC BOOST_DLL_USE_STD_FS)
# where the kernel looks for its plugins, relative to <prefix>: where they are installed
target_compile_definitions(xplore_kernel PRIVATE XPLORE_PLUGIN_INSTALL_DIR="${XPLORE_PLUGIN_INSTALL_DIR}")
target_link_libraries(xplore_kernel PUBLIC xplore_sdk xplore_conformance tomlplusplus::tomlplusplus Boost::headers ${CMAKE_DL_LIBS} Threads::Threads
  PNG::PNG GIF::GIF PkgConfig::nettle)

# the command line is CLI11's (Debian's libcli11-dev, header-only); `xplore new` writes
# plugin projects from kernel/templates, built in
find_package(CLI11 CONFIG REQUIRED)
include(cmake/embed_templates.cmake)
xplore_embed_templates(${CMAKE_CURRENT_SOURCE_DIR}/templates ${CMAKE_CURRENT_BINARY_DIR}/plugin_templates.cc)
add_executable(xplore src/main.cc src/commands.cc src/new_plugin.cc ${CMAKE_CURRENT_BINARY_DIR}/plugin_templates.cc)
target_include_directories(xplore PRIVATE src)
target_compile_definitions(xplore PRIVATE XPLORE_CMAKE_INSTALL_DIR="${XPLORE_CMAKE_INSTALL_DIR}")
add_executable(xplore::xplore ALIAS xplore)
target_link_libraries(xplore PRIVATE xplore_kernel CLI11::CLI11)
xplore_cold_code(xplore)
set_target_properties(xplore PROPERTIES EXPORT_NAME xplore)
install(TARGETS xplore EXPORT xploreTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
add_subdirectory(python)
