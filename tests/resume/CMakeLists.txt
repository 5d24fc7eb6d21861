# Exact resume: SIGKILL at a random moment, `xplore resume`, identical metrics.
add_test(NAME resume.sigkill_then_resume_matches
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/kill_resume.sh $<TARGET_FILE:xplore>
          ${PROJECT_SOURCE_DIR}/tests/cli/data/tiny.toml ${CMAKE_CURRENT_BINARY_DIR}/work
          --set trainer.total_steps=40000 --set trainer.eval_every=2000 --set trainer.checkpoint_every=5500
          --set learner.hidden=64)
set_tests_properties(resume.sigkill_then_resume_matches PROPERTIES LABELS resume TIMEOUT 300)
