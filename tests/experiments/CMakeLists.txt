# SPDX-License-Identifier: MIT
# Every short CI variant of an experiment manifest (experiments/**/ci/*.toml) runs end to
# end, so the long paper manifests beside them cannot rot.
file(GLOB_RECURSE ci_manifests CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/experiments/*/ci/*.toml)
foreach(manifest ${ci_manifests})
  file(RELATIVE_PATH rel ${PROJECT_SOURCE_DIR}/experiments ${manifest})
  string(REGEX REPLACE "[/.]" "_" test_name ${rel})
  # a manifest of a plugin left out of this build is left out too
  file(READ ${manifest} text)
  if(text MATCHES "id = \"mujoco/" AND NOT TARGET mujoco)
    continue()
  endif()
  add_test(NAME experiment.${test_name}
    COMMAND $<TARGET_FILE:xplore> run ${manifest} --force --set trainer.progress=false
            --set run.output=${CMAKE_CURRENT_BINARY_DIR}/runs)
  set_tests_properties(experiment.${test_name} PROPERTIES LABELS experiment TIMEOUT 600)
endforeach()

# every paper sweep at a tiny budget, with the learner shrunk
if(TARGET mujoco)
  foreach(name benchmark table1 ablations)
    add_test(NAME experiment.paper_${name}
      COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/paper_sweep.sh $<TARGET_FILE:xplore> ${PROJECT_SOURCE_DIR}/experiments/paper/${name}.toml
              ${CMAKE_CURRENT_BINARY_DIR}/paper_${name}
              --set learner.hidden=16 --set learner.cem_samples=8 --set learner.cem_elites=2)
    set_tests_properties(experiment.paper_${name} PROPERTIES LABELS experiment TIMEOUT 600)
  endforeach()
endif()
if(TARGET minatar)
  add_test(NAME experiment.paper_pixel_games
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/paper_sweep.sh $<TARGET_FILE:xplore> ${PROJECT_SOURCE_DIR}/experiments/paper/pixel_games.toml
            ${CMAKE_CURRENT_BINARY_DIR}/paper_pixel_games --set learner.hidden=16 --set learner.conv_filters=4)
  set_tests_properties(experiment.paper_pixel_games PROPERTIES LABELS experiment TIMEOUT 600)
endif()

# every reference study's sweep file (experiments/reference, issue 16) at the same tiny
# budget, so the committed studies can always be run again
if(TARGET mujoco AND TARGET minatar)
  foreach(name sparse_half_cheetah sparse_half_cheetah_long sparse_half_cheetah_ratio local_max_escape local_max_escape_long local_max_escape_3000
               fetch_push fetch_push_long half_cheetah_td3
               minatar)
    set(shrink --set learner.hidden=16)
    if(NOT name STREQUAL "minatar")
      list(APPEND shrink --set learner.cem_samples=8 --set learner.cem_elites=2)
    endif()
    add_test(NAME experiment.reference_${name}
      COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/paper_sweep.sh $<TARGET_FILE:xplore>
              ${PROJECT_SOURCE_DIR}/experiments/reference/${name}/sweep.toml ${CMAKE_CURRENT_BINARY_DIR}/reference_${name}
              ${shrink})
    set_tests_properties(experiment.reference_${name} PROPERTIES LABELS experiment TIMEOUT 600)
  endforeach()
endif()

# the RLtools-settings TD3 manifest of the speed check (issue 6) runs end to end and writes
# a sane last row (10000 steps, 50 episodes, finite losses, no evaluation); its speed is
# measured by tests/bench/pendulum_td3_speed.sh, never asserted here
add_test(NAME experiment.bench_pendulum_td3_rltools
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/pendulum_td3_rltools.sh $<TARGET_FILE:xplore>
          ${PROJECT_SOURCE_DIR}/experiments/bench/pendulum_td3_rltools.toml ${CMAKE_CURRENT_BINARY_DIR}/pendulum_td3_rltools)
set_tests_properties(experiment.bench_pendulum_td3_rltools PROPERTIES LABELS experiment TIMEOUT 300)
