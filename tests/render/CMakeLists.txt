# SPDX-License-Identifier: MIT
# `xplore render`: offscreen MuJoCo frames to mp4, gif and png, checked with ffprobe.
if(TARGET mujoco)
  add_test(NAME render.halfcheetah_mp4_gif_png
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/render_run.sh $<TARGET_FILE:xplore>
            ${CMAKE_CURRENT_SOURCE_DIR}/half_cheetah_tiny.toml ${CMAKE_CURRENT_BINARY_DIR}/work)
  set_tests_properties(render.halfcheetah_mp4_gif_png PROPERTIES LABELS render TIMEOUT 300)
endif()
