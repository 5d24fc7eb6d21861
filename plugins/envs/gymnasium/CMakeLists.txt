# SPDX-License-Identifier: MIT
# gymnasium/Env-v0: the plugin (no Python in it) and its host library (all the Python),
# which lands in gymnasium/ below the plugin folder, where the loader does not look.
if(NOT XPLORE_PYTHON)
  message(STATUS "plugins/envs/gymnasium left out: XPLORE_PYTHON is OFF")
  return()
endif()
find_package(Python 3.9 COMPONENTS Interpreter Development.Module)
if(NOT Python_FOUND)
  message(STATUS "plugins/envs/gymnasium left out: no Python headers (python3-dev)")
  return()
endif()
xplore_add_plugin(gymnasium SOURCES plugin.cc LIBRARIES ${CMAKE_DL_LIBS})
target_compile_definitions(gymnasium PRIVATE
  XPLORE_LIBPYTHON="libpython${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}.so.1.0"
  XPLORE_GYMNASIUM_PYTHON="${Python_EXECUTABLE}")

# Python::Module: Python's headers, and no libpython linked in (its symbols come from the
# process, see plugin.cc)
add_library(gymnasium_host MODULE host.cc)
target_link_libraries(gymnasium_host PRIVATE xplore::sdk Python::Module)
set_target_properties(gymnasium_host PROPERTIES PREFIX "" OUTPUT_NAME xplore_gymnasium_host
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
  LIBRARY_OUTPUT_DIRECTORY ${XPLORE_PLUGIN_OUTPUT_DIR}/gymnasium)
add_dependencies(gymnasium gymnasium_host)
install(TARGETS gymnasium_host LIBRARY DESTINATION ${XPLORE_PLUGIN_INSTALL_DIR}/gymnasium)
xplore_add_conformance_tests(gymnasium ARGS --set gymnasium_id=Pendulum-v1)
