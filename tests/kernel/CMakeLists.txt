# Tests of kernel internals, linked against the kernel library.
add_executable(kernel_test tensorboard_test.cc image_files_test.cc)
target_link_libraries(kernel_test PRIVATE xplore_kernel GTest::gtest GTest::gtest_main)
target_compile_definitions(kernel_test PRIVATE XPLORE_BIN="$<TARGET_FILE:xplore>"
  XPLORE_CLI_DATA="${PROJECT_SOURCE_DIR}/tests/cli/data")
add_dependencies(kernel_test xplore classic td3_cem epsilon_greedy)
gtest_discover_tests(kernel_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS kernel)
