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
