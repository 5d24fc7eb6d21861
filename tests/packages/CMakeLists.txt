# SPDX-License-Identifier: MIT
# The Debian packages (`cpack -G DEB`, packaging/debian.cmake): built from this build,
# inspected, unpacked into an empty root and checked there, with a third-party plugin
# built against the packaged SDK.

# the first-party plugins this build makes (the package must hold each one)
function(xplore_collect_plugins dir out)
  set(found ${${out}})
  get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  foreach(t ${targets})
    get_target_property(type ${t} TYPE)
    get_target_property(where ${t} LIBRARY_OUTPUT_DIRECTORY)
    if(type STREQUAL "MODULE_LIBRARY" AND where STREQUAL XPLORE_PLUGIN_OUTPUT_DIR)
      list(APPEND found "$<TARGET_FILE_NAME:${t}>")
    endif()
  endforeach()
  get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  foreach(sub ${subdirs})
    xplore_collect_plugins(${sub} found)
  endforeach()
  set(${out} ${found} PARENT_SCOPE)
endfunction()
set(plugin_files "")
xplore_collect_plugins(${PROJECT_SOURCE_DIR}/plugins plugin_files)

add_test(NAME packages.deb_build_inspect_check
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/packages.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/work ${plugin_files})
set_tests_properties(packages.deb_build_inspect_check PROPERTIES LABELS packages TIMEOUT 900 COST 40)
