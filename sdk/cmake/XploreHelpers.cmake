# SPDX-License-Identifier: MIT
# CMake helpers for plugin authors; used by the main build and shipped with the SDK.
#
#   xplore_add_plugin(my_explorer SOURCES my_explorer.cc [LIBRARIES ...])
#   xplore_add_conformance_tests(my_explorer)
include_guard(GLOBAL)

# Builds a plugin .so (MODULE library) against the SDK with hidden visibility, so only the
# entry point is exported. In the main build it lands in the kernel's plugin folder.
# When the sources hold a plugin.cc (the entry point) and others, the others compile once
# into an object library, NAME_components, which the .so links and the plugin's unit
# tests can link too (target_link_libraries(my_test PRIVATE NAME_components)), so no
# source is compiled twice.
function(xplore_add_plugin name)
  cmake_parse_arguments(ARG "" "OUTPUT_NAME" "SOURCES;LIBRARIES" ${ARGN})
  if(NOT ARG_SOURCES)
    message(FATAL_ERROR "xplore_add_plugin(${name}): SOURCES is required")
  endif()
  set(entry_sources ${ARG_SOURCES})
  list(FILTER entry_sources INCLUDE REGEX "(^|/)plugin\\.cc$")
  set(component_sources ${ARG_SOURCES})
  list(FILTER component_sources EXCLUDE REGEX "(^|/)plugin\\.cc$")
  if(entry_sources AND component_sources)
    add_library(${name}_components OBJECT ${component_sources})
    target_link_libraries(${name}_components PUBLIC xplore::sdk ${ARG_LIBRARIES})
    set_target_properties(${name}_components PROPERTIES
      POSITION_INDEPENDENT_CODE ON
      CXX_VISIBILITY_PRESET hidden
      VISIBILITY_INLINES_HIDDEN ON)
    add_library(${name} MODULE ${entry_sources})
    target_link_libraries(${name} PRIVATE ${name}_components)
  else()
    add_library(${name} MODULE ${ARG_SOURCES})
  endif()
  target_link_libraries(${name} PRIVATE xplore::sdk ${ARG_LIBRARIES})
  if(NOT ARG_OUTPUT_NAME)
    set(ARG_OUTPUT_NAME "xplore_${name}")
  endif()
  set_target_properties(${name} PROPERTIES
    PREFIX ""
    OUTPUT_NAME ${ARG_OUTPUT_NAME}
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON)
  if(DEFINED XPLORE_PLUGIN_OUTPUT_DIR)
    set_target_properties(${name} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${XPLORE_PLUGIN_OUTPUT_DIR})
  endif()
  if(DEFINED XPLORE_PLUGIN_INSTALL_DIR AND NOT ARG_NO_INSTALL)
    install(TARGETS ${name} LIBRARY DESTINATION ${XPLORE_PLUGIN_INSTALL_DIR})
  endif()
endfunction()

# Adds a CTest test that runs every conformance suite on every component of a plugin
# target, through the same loader and checks as `xplore check`.
function(xplore_add_conformance_tests target)
  cmake_parse_arguments(ARG "" "NAME" "ARGS" ${ARGN})
  if(NOT ARG_NAME)
    set(ARG_NAME "conformance.${target}")
  endif()
  add_test(NAME ${ARG_NAME} COMMAND xplore::xplore check $<TARGET_FILE:${target}> ${ARG_ARGS})
  set_tests_properties(${ARG_NAME} PROPERTIES LABELS conformance)
endfunction()
