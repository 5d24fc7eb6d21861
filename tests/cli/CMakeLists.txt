# End-to-end tests of the `xplore` command: manifests, errors, runs, listings, checks.
add_executable(cli_test cli_test.cc)
target_link_libraries(cli_test PRIVATE GTest::gtest GTest::gtest_main)
target_compile_definitions(cli_test PRIVATE
  XPLORE_BIN="$<TARGET_FILE:xplore>"
  XPLORE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  XPLORE_FIXTURE_DIR="${CMAKE_BINARY_DIR}/tests/fixture_plugins"
  XPLORE_CLI_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
add_dependencies(cli_test xplore classic td3_cem epsilon_greedy)
gtest_discover_tests(cli_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS cli)
