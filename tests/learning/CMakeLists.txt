# Learning checks: fixed seeds and budgets, asserting the outcome.
set(expect ${CMAKE_CURRENT_SOURCE_DIR}/expect_eval.sh)

# TD3-CEM with Gaussian noise solves Pendulum-v1: mean return over 10 greedy episodes >= -200
add_test(NAME learning.pendulum_td3_cem
  COMMAND ${expect} $<TARGET_FILE:xplore> ${PROJECT_SOURCE_DIR}/experiments/pendulum_td3_cem.toml
          ${CMAKE_CURRENT_BINARY_DIR}/pendulum_td3_cem eval_return -200)
set_tests_properties(learning.pendulum_td3_cem PROPERTIES LABELS learning TIMEOUT 600)

# the quickstart runs and shows learning
add_test(NAME learning.quickstart
  COMMAND ${expect} $<TARGET_FILE:xplore> ${PROJECT_SOURCE_DIR}/experiments/quickstart.toml
          ${CMAKE_CURRENT_BINARY_DIR}/quickstart eval_return -400)
set_tests_properties(learning.quickstart PROPERTIES LABELS learning TIMEOUT 600)

# dueling double DQN with epsilon-greedy solves CartPole-v1: an evaluation (10 greedy
# episodes) returns at least 475 within 60k steps (DQN oscillates on CartPole after
# solving it, so the check is "solved within the budget", not "solved at the end")
add_test(NAME learning.cartpole_ddqn
  COMMAND ${expect} $<TARGET_FILE:xplore> ${PROJECT_SOURCE_DIR}/experiments/ddqn/cartpole.toml
          ${CMAKE_CURRENT_BINARY_DIR}/cartpole_ddqn eval_return 475 --best)
set_tests_properties(learning.cartpole_ddqn PROPERTIES LABELS learning TIMEOUT 600)
