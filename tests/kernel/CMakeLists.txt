# SPDX-License-Identifier: MIT
# Tests of kernel internals, linked against the kernel library.
add_executable(kernel_test tensorboard_test.cc image_files_test.cc)
xplore_test_program(kernel_test)
target_link_libraries(kernel_test PRIVATE xplore_kernel GTest::gtest GTest::gtest_main)
target_compile_definitions(kernel_test PRIVATE XPLORE_BIN="$<TARGET_FILE:xplore>"
  XPLORE_CLI_DATA="${PROJECT_SOURCE_DIR}/tests/cli/data")
add_dependencies(kernel_test xplore classic td3_cem epsilon_greedy)
gtest_discover_tests(kernel_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS kernel)

# no heap allocation in the steady-state training loop, over real manifests and plugins
# (its own program: it interposes malloc)
if(TARGET mujoco)
  add_executable(training_loop_test training_loop_test.cc)
  xplore_test_program(training_loop_test)
  target_link_libraries(training_loop_test PRIVATE xplore_kernel GTest::gtest GTest::gtest_main)
  target_include_directories(training_loop_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(training_loop_test PRIVATE XPLORE_PLUGIN_DIR="${XPLORE_PLUGIN_OUTPUT_DIR}"
                                                              XPLORE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(training_loop_test mujoco classic minatar td3_cem ddqn qxplore rnd epsilon_greedy)
  gtest_discover_tests(training_loop_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS kernel)
endif()
