# Exact resume: SIGKILL at a random moment, `xplore resume`, identical metrics.
add_test(NAME resume.sigkill_then_resume_matches
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/kill_resume.sh $<TARGET_FILE:xplore>
          ${PROJECT_SOURCE_DIR}/tests/cli/data/tiny.toml ${CMAKE_CURRENT_BINARY_DIR}/work
          --set trainer.total_steps=40000 --set trainer.eval_every=2000 --set trainer.checkpoint_every=5500
          --set learner.hidden=64)
set_tests_properties(resume.sigkill_then_resume_matches PROPERTIES LABELS resume TIMEOUT 300)

# damaged checkpoints (issue 9): the newest cut short, emptied or with a flipped byte is named
# and skipped for the previous one, with metrics identical to an uninterrupted run; every
# checkpoint damaged fails clearly and changes nothing
add_test(NAME resume.corrupt_checkpoint_falls_back
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/corrupt_checkpoint.sh $<TARGET_FILE:xplore>
          ${PROJECT_SOURCE_DIR}/tests/cli/data/tiny.toml ${CMAKE_CURRENT_BINARY_DIR}/corrupt
          --set trainer.total_steps=2400 --set trainer.eval_every=200 --set trainer.checkpoint_every=800)
set_tests_properties(resume.corrupt_checkpoint_falls_back PROPERTIES LABELS resume TIMEOUT 300)
