# SPDX-License-Identifier: MIT
# The MuJoCo envs plugin: the cheetah tasks and the Fetch tasks, on MuJoCo 2.2 (Debian's
# libmujoco-dev, whose CMake package also needs OpenGL's dev files: libgl-dev,
# libopengl-dev). packaging/setup.sh installs them; to build without this plugin, pass
# -DXPLORE_EXCLUDE_PLUGINS=mujoco.
find_package(mujoco 2.2 CONFIG)
if(NOT mujoco_FOUND)
  message(FATAL_ERROR "xplore: MuJoCo 2.2 not found (run packaging/setup.sh: libmujoco-dev, libgl-dev, "
                      "libopengl-dev), or leave the plugin out with -DXPLORE_EXCLUDE_PLUGINS=mujoco")
endif()

# Debian's target lists /usr/include/libqhull_r/, which only libqhull-dev provides and
# MuJoCo's public headers never include: drop it so CMake does not reject the target.
get_target_property(mujoco_includes mujoco::mujoco INTERFACE_INCLUDE_DIRECTORIES)
list(FILTER mujoco_includes EXCLUDE REGEX "libqhull")
set_target_properties(mujoco::mujoco PROPERTIES
  INTERFACE_INCLUDE_DIRECTORIES "${mujoco_includes}"
  IMPORTED_GLOBAL TRUE)  # the unit tests and the benchmark link it too

xplore_add_plugin(mujoco SOURCES
  plugin.cc
  model_files.cc
  sim.cc
  half_cheetah.cc
  fetch.cc
  offscreen_gl.cc
  scene_renderer.cc
  LIBRARIES mujoco::mujoco ${CMAKE_DL_LIBS})

# the MJCF models live beside the plugin, in the build tree as in the install tree
if(DEFINED XPLORE_PLUGIN_OUTPUT_DIR)
  set(mujoco_model_build_dir ${XPLORE_PLUGIN_OUTPUT_DIR}/mujoco_models)
else()
  set(mujoco_model_build_dir ${CMAKE_CURRENT_BINARY_DIR}/mujoco_models)
endif()
file(GLOB model_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/models/*.xml)
foreach(model ${model_files})
  get_filename_component(model_name ${model} NAME)
  configure_file(${model} ${mujoco_model_build_dir}/${model_name} COPYONLY)
endforeach()
install(FILES ${model_files} DESTINATION ${XPLORE_PLUGIN_INSTALL_DIR}/mujoco_models)

xplore_add_conformance_tests(mujoco)
