# SPDX-License-Identifier: MIT
# Exact resume: SIGKILL at a random moment, `xplore resume`, identical metrics.
add_test(NAME resume.sigkill_then_resume_matches
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/kill_resume.sh $<TARGET_FILE:xplore>
          ${PROJECT_SOURCE_DIR}/tests/cli/data/tiny.toml ${CMAKE_CURRENT_BINARY_DIR}/work
          --set trainer.total_steps=20000 --set trainer.eval_every=2000 --set trainer.checkpoint_every=5500
          --set learner.hidden=64)
set_tests_properties(resume.sigkill_then_resume_matches PROPERTIES LABELS resume TIMEOUT 300)
# ... and the same check refuses a run that never checkpoints (issue 17, item 6): the
# earlier script killed it, resumed from step 0 and passed without restoring anything
add_test(NAME selftest.kill_resume_needs_a_checkpoint
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/kill_resume.sh $<TARGET_FILE:xplore>
          ${PROJECT_SOURCE_DIR}/tests/cli/data/tiny.toml ${CMAKE_CURRENT_BINARY_DIR}/selftest_no_checkpoint
          --set trainer.total_steps=3000 --set trainer.eval_every=250 --set trainer.checkpoint_every=1000000)
set_tests_properties(selftest.kill_resume_needs_a_checkpoint PROPERTIES LABELS selftest TIMEOUT 120
  PASS_REGULAR_EXPRESSION "wrote no checkpoint before its end: nothing to resume from"
  FAIL_REGULAR_EXPRESSION "metrics.csv identical")

# damaged checkpoints (issue 9): the newest cut short, emptied or with a flipped byte is named
# and skipped for the previous one, with metrics identical to an uninterrupted run; every
# checkpoint damaged fails clearly and changes nothing
add_test(NAME resume.corrupt_checkpoint_falls_back
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/corrupt_checkpoint.sh $<TARGET_FILE:xplore>
          ${PROJECT_SOURCE_DIR}/tests/cli/data/tiny.toml ${CMAKE_CURRENT_BINARY_DIR}/corrupt
          --set trainer.total_steps=2400 --set trainer.eval_every=200 --set trainer.checkpoint_every=800)
set_tests_properties(resume.corrupt_checkpoint_falls_back PROPERTIES LABELS resume TIMEOUT 300)

# Exact resume for every explorer, DDQN on a MinAtar game, a MuJoCo and a Bullet task
# (issue 17): each run killed three times at random moments, resumed at 1 and 2 threads
# in turn, and compared with an uninterrupted 1-thread run
function(xplore_kill_resume_case name)
  add_test(NAME resume.killed_three_times_${name}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/kill_resume_many.sh $<TARGET_FILE:xplore>
            ${PROJECT_SOURCE_DIR}/tests/cli/data/tiny.toml ${CMAKE_CURRENT_BINARY_DIR}/many_${name} 3
            --set trainer.eval_every=500 --set trainer.checkpoint_every=700 ${ARGN})
  # minutes under ASan (the sanitizer step runs the QXplore and DDQN cases): a long limit
  set_tests_properties(resume.killed_three_times_${name} PROPERTIES LABELS resume TIMEOUT 900)
endfunction()
set(pendulum --set trainer.total_steps=4500 --set learner.hidden=64)
xplore_kill_resume_case(epsilon_greedy ${pendulum})
xplore_kill_resume_case(rnd ${pendulum} "--set" "explorer={ id = \"rnd-v1\", hidden = 32, output = 32 }")
xplore_kill_resume_case(dora ${pendulum} "--set" "explorer={ id = \"dora-v1\", hidden = 32 }")
xplore_kill_resume_case(qxplore ${pendulum} "--set" "explorer={ id = \"qxplore-v1\" }")
xplore_kill_resume_case(qxplore_single_policy ${pendulum} "--set" "explorer={ id = \"qxplore-v1\", single_policy = true }")
xplore_kill_resume_case(ddqn_minatar_breakout --set env.id=minatar/Breakout-v0 --set trainer.total_steps=5000
  --set trainer.batch_size=32 "--set" "learner={ id = \"ddqn-v1\", hidden = 32, conv_filters = 8 }"
  "--set" "explorer={ id = \"epsilon_greedy-v1\", decay_steps = 2000 }")
xplore_kill_resume_case(mujoco_half_cheetah --set env.id=mujoco/HalfCheetah-v2 --set env.max_episode_steps=200
  --set trainer.total_steps=4500 --set learner.hidden=64)
xplore_kill_resume_case(bullet_half_cheetah --set env.id=bullet/HalfCheetah-v2 --set env.max_episode_steps=200
  --set trainer.total_steps=4500 --set learner.hidden=64)
