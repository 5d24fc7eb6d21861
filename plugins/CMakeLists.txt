# SPDX-License-Identifier: MIT
# First-party plugins; each folder is one .so built with xplore_add_plugin().
# XPLORE_EXCLUDE_PLUGINS (a list of folder names, e.g. "mujoco;bullet") leaves some out.
set(XPLORE_EXCLUDE_PLUGINS "" CACHE STRING "plugin folders not to build")
foreach(group envs learners explorers)
  file(GLOB plugin_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/${group}/*)
  foreach(dir ${plugin_dirs})
    get_filename_component(plugin_name ${dir} NAME)
    if(EXISTS ${dir}/CMakeLists.txt AND NOT plugin_name IN_LIST XPLORE_EXCLUDE_PLUGINS)
      add_subdirectory(${dir})
    endif()
  endforeach()
endforeach()
