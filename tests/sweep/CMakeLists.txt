# SPDX-License-Identifier: MIT
# `xplore sweep` on this machine: variants x grid x seeds, failures, resubmission, SIGKILL
# and resume, status and plot.
add_test(NAME sweep.local_pool_end_to_end
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sweep_local.sh $<TARGET_FILE:xplore> ${CMAKE_CURRENT_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/work)
set_tests_properties(sweep.local_pool_end_to_end PROPERTIES LABELS sweep TIMEOUT 300)

# the quickstart (the README's main job) shows the paper in miniature, as the README's
# table says, and prints that table line for line: QXplore's greedy policy reaches
# MountainCarContinuous's goal in all 3 of its seeds (3 at the end), epsilon-greedy's in
# none (over seeds 1-10: 10 and 0, experiments/reference/quickstart_ratio and
# quickstart_seeds). Its sweep runs two at a time, so the test holds two of CTest's slots.
add_test(NAME learning.quickstart_qxplore_beats_epsilon_greedy
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sweep_reaching.sh $<TARGET_FILE:xplore> ${PROJECT_SOURCE_DIR}/experiments/quickstart.toml
          ${CMAKE_CURRENT_BINARY_DIR}/quickstart --readme ${PROJECT_SOURCE_DIR}/README.md qxplore:3:3 epsilon_greedy:0:0)
set_tests_properties(learning.quickstart_qxplore_beats_epsilon_greedy PROPERTIES LABELS learning TIMEOUT 900 PROCESSORS 2 COST 300)
