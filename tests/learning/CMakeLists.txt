# SPDX-License-Identifier: MIT
# Learning checks: fixed seeds and budgets, asserting the outcome.
set(expect ${CMAKE_CURRENT_SOURCE_DIR}/expect_eval.sh)

# the judge itself (issue 17, item 6): it refuses a missing, empty or column-less
# metrics.csv and an empty cell, fails a value under the bar, and passes a real one; the
# earlier awk passed the first three (its END overrode the exit 2)
add_test(NAME selftest.expect_eval_fails_when_it_should
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/expect_eval_fails_when_it_should.sh ${CMAKE_CURRENT_BINARY_DIR}/expect_eval_selftest)
set_tests_properties(selftest.expect_eval_fails_when_it_should PROPERTIES LABELS selftest TIMEOUT 60)

# TD3-CEM with Gaussian noise solves Pendulum-v1: mean return over 10 greedy episodes >= -200
add_test(NAME learning.pendulum_td3_cem
  COMMAND ${expect} $<TARGET_FILE:xplore> ${PROJECT_SOURCE_DIR}/experiments/pendulum_td3_cem.toml
          ${CMAKE_CURRENT_BINARY_DIR}/pendulum_td3_cem eval_return -200)
set_tests_properties(learning.pendulum_td3_cem PROPERTIES LABELS learning TIMEOUT 600 COST 50)

# ... and meets the same bar on Gymnasium's own Pendulum-v1, hosted by gymnasium/Env-v0 in
# the command line's embedded interpreter (issue 19; seed 2: -127.6 at 8000 steps)
if(TARGET gymnasium)
  add_test(NAME learning.pendulum_td3_cem_gymnasium
    COMMAND ${expect} $<TARGET_FILE:xplore> ${PROJECT_SOURCE_DIR}/experiments/pendulum_td3_cem.toml
            ${CMAKE_CURRENT_BINARY_DIR}/pendulum_td3_cem_gymnasium eval_return -200
            --set "env={ id = \"gymnasium/Env-v0\", gymnasium_id = \"Pendulum-v1\" }")
  set_tests_properties(learning.pendulum_td3_cem_gymnasium PROPERTIES LABELS learning TIMEOUT 600 COST 50)
endif()

# TD3 (td3_cem's actor option) at RLtools' benchmark settings, the speed check's manifest,
# also learns: one greedy evaluation (10 episodes) after its 10000 steps returns at least
# -400 (seed 1: -121; seeds 1-8: -116 to -197; the untrained actor: -1306)
add_test(NAME learning.pendulum_td3_rltools
  COMMAND ${expect} $<TARGET_FILE:xplore> ${PROJECT_SOURCE_DIR}/experiments/bench/pendulum_td3_rltools.toml
          ${CMAKE_CURRENT_BINARY_DIR}/pendulum_td3_rltools eval_return -400 --set trainer.eval_every=10000)
set_tests_properties(learning.pendulum_td3_rltools PROPERTIES LABELS learning TIMEOUT 300)

# (the quickstart, a sweep, is checked in tests/sweep)

# dueling double DQN with epsilon-greedy solves CartPole-v1: an evaluation (10 greedy
# episodes) returns at least 475 within 60k steps (DQN oscillates on CartPole after
# solving it, so the check is "solved within the budget", not "solved at the end")
add_test(NAME learning.cartpole_ddqn
  COMMAND ${expect} $<TARGET_FILE:xplore> ${PROJECT_SOURCE_DIR}/experiments/ddqn/cartpole.toml
          ${CMAKE_CURRENT_BINARY_DIR}/cartpole_ddqn eval_return 475 --best)
set_tests_properties(learning.cartpole_ddqn PROPERTIES LABELS learning TIMEOUT 600)

# QXplore escapes MountainCarContinuous's do-nothing maximum and epsilon-greedy does not
# (issue 4): checked by the quickstart's sweep (tests/sweep: 3 of 3 against 0 of 3, the
# manifests of experiments/qxplore/mountain_car_*.toml at batch 128 and R_Q 0.5; seeds 1-10
# give 10 and 0, experiments/reference/quickstart_ratio and quickstart_seeds). The two
# ten- and five-seed checks of those manifests that stood here (at batch 64: 8 of 10 and 0
# of 5) ran the same experiment again for 18 CPU-minutes and were dropped to keep the
# suite under 30 minutes.
set(seeds ${CMAKE_CURRENT_SOURCE_DIR}/seeds_reaching.sh)

# dueling double DQN with MinAtar's conv network beats a random policy on MinAtar
# Breakout after 20k steps, the end of its epsilon decay: the final greedy evaluation (20
# episodes) returns at least 2.0, five times the random policy's 0.40 (issue 7). Seed 1,
# run to the manifest's 40k: 1.55, 3.6, 4.0 and 4.8 at 10k to 40k; the check stops at 20k
# to spend 75 CPU-s less.
add_test(NAME learning.minatar_breakout_ddqn
  COMMAND ${expect} $<TARGET_FILE:xplore> ${PROJECT_SOURCE_DIR}/experiments/minatar/breakout_ddqn.toml
          ${CMAKE_CURRENT_BINARY_DIR}/minatar_breakout_ddqn eval_return 2.0 --set trainer.total_steps=20000)
set_tests_properties(learning.minatar_breakout_ddqn PROPERTIES LABELS learning TIMEOUT 900 COST 100)

# QXplore and RND find DeepSea's far reward; epsilon-greedy does not (issue 4, the discrete
# half): on a 13 x 13 DeepSea with bsuite's per-cell action mapping, at the same dueling
# double DQN, epsilon schedule per env step and budget of 30000 env steps (2308 episodes,
# against the ~2^13 = 8192 that dithering needs), the final greedy evaluation collects the
# +1 in >= 4 of 7 seeds with QXplore, >= 3 of 4 with RND, and in <= 1 of 3 with
# epsilon-greedy. Measured over seeds 1..30 (qxplore, epsilon-greedy) and 1..20 (rnd):
# 26/30, 20/20, 4/30 with Eigen's AVX2 kernel; with the SDK's own AVX2 kernel (issue 18:
# the same arithmetic in another order, so other trajectories) QXplore's is 23/30 (seeds 4,
# 5, 10, 11, 13, 22 and 28 never find it), the same rate within the noise of 30 seeds:
# seeds 1..7 give 5, RND's 1..4 give 4 and epsilon-greedy's 1..3 give 0. Each bar fails a
# build on the luck of its bits alone with a chance of about 5% at those rates (QXplore at
# 0.77: P(<= 3 of 7) = 0.054; RND at 0.95: P(<= 2 of 4) = 0.014; epsilon-greedy at 0.13:
# P(>= 2 of 3) = 0.046). The bars were 6 of 10, 4 of 5 and <= 1 of 5 (the same chances
# within a point, 0.057, 0.023 and 0.13) until 2026-12-24, cut to seven, four and three
# seeds to spend 74 CPU-s less (the suite's 30 minutes); about 185 s of CPU for the three.
add_test(NAME learning.deep_sea_qxplore
  COMMAND ${seeds} $<TARGET_FILE:xplore> ${PROJECT_SOURCE_DIR}/experiments/deep_sea/deep_sea_qxplore.toml
          ${CMAKE_CURRENT_BINARY_DIR}/deep_sea_qxplore 1,2,3,4,5,6,7 0.9 4 7)
set_tests_properties(learning.deep_sea_qxplore PROPERTIES LABELS learning TIMEOUT 900 COST 100)
add_test(NAME learning.deep_sea_rnd
  COMMAND ${seeds} $<TARGET_FILE:xplore> ${PROJECT_SOURCE_DIR}/experiments/deep_sea/deep_sea_rnd.toml
          ${CMAKE_CURRENT_BINARY_DIR}/deep_sea_rnd 1,2,3,4 0.9 3 4)
set_tests_properties(learning.deep_sea_rnd PROPERTIES LABELS learning TIMEOUT 900 COST 60)
add_test(NAME learning.deep_sea_epsilon_greedy
  COMMAND ${seeds} $<TARGET_FILE:xplore> ${PROJECT_SOURCE_DIR}/experiments/deep_sea/deep_sea_epsilon_greedy.toml
          ${CMAKE_CURRENT_BINARY_DIR}/deep_sea_epsilon_greedy 1,2,3 0.9 0 1)
set_tests_properties(learning.deep_sea_epsilon_greedy PROPERTIES LABELS learning TIMEOUT 900 COST 30)
