# SPDX-License-Identifier: MIT
# Long runs hold steady (issue 17): the short CI form of the million-step run of
# experiments/reference/long_run, checking its resident memory stays within 2% after warm-up.
# 5000 steps: the band is taken from the second evaluation (2000) on, so four evaluations
# and two checkpoints are in it (at 8000 steps the curve was 19.0 MiB flat from 2000 on).
add_test(NAME long.resident_memory_holds_steady
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/steady.sh $<TARGET_FILE:xplore>
          ${PROJECT_SOURCE_DIR}/experiments/reference/long_run/manifest.toml ${CMAKE_CURRENT_BINARY_DIR}/work
          --set trainer.total_steps=5000 --set trainer.eval_every=1000 --set trainer.checkpoint_every=2000
          --set trainer.replay_capacity=100000 --set trainer.warmup_steps=1000)
set_tests_properties(long.resident_memory_holds_steady PROPERTIES LABELS long TIMEOUT 600 COST 45)
