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

# every paper sweep (experiments/paper/*.toml with a [sweep] table) at a tiny budget
file(GLOB paper_sweeps CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/experiments/paper/*.toml)
foreach(sweep ${paper_sweeps})
  file(READ ${sweep} text)
  if(NOT text MATCHES "\n\\[sweep\\]" OR NOT TARGET mujoco)
    continue()
  endif()
  get_filename_component(name ${sweep} NAME_WE)
  add_test(NAME experiment.paper_${name}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/paper_sweep.sh $<TARGET_FILE:xplore> ${sweep} ${CMAKE_CURRENT_BINARY_DIR}/paper_${name})
  set_tests_properties(experiment.paper_${name} PROPERTIES LABELS experiment TIMEOUT 600)
endforeach()
