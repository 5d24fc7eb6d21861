# SPDX-License-Identifier: MIT
# End-to-end tests of the `xplore` command: manifests, errors, runs, listings, checks.
add_executable(cli_test cli_test.cc command_line_test.cc report_test.cc)
xplore_test_program(cli_test)
target_link_libraries(cli_test PRIVATE GTest::gtest GTest::gtest_main)
target_compile_definitions(cli_test PRIVATE
  XPLORE_BIN="$<TARGET_FILE:xplore>"
  XPLORE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  XPLORE_FIXTURE_DIR="${CMAKE_BINARY_DIR}/tests/fixture_plugins"
  XPLORE_CLI_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
add_dependencies(cli_test xplore classic minatar td3_cem ddqn epsilon_greedy qxplore rnd)
gtest_discover_tests(cli_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS cli)

# a run whose checkpoints will not fit on the disk is refused at start (issue 5)
add_test(NAME cli.disk_too_small_for_checkpoints_is_refused_at_start
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/disk_space.sh $<TARGET_FILE:xplore> ${CMAKE_CURRENT_SOURCE_DIR}/data/tiny.toml
          ${CMAKE_CURRENT_BINARY_DIR}/disk_space)
set_tests_properties(cli.disk_too_small_for_checkpoints_is_refused_at_start PROPERTIES LABELS cli TIMEOUT 120 SKIP_RETURN_CODE 77)

# the bad-manifest corpus (issue 9): every case exits 2 with one error naming its file:line:column
# and what was expected, and leaves no run folder
add_test(NAME cli.bad_manifest_corpus
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bad_manifests.sh $<TARGET_FILE:xplore> ${CMAKE_CURRENT_SOURCE_DIR}/bad_manifests
          ${CMAKE_CURRENT_BINARY_DIR}/bad_manifests)
set_tests_properties(cli.bad_manifest_corpus PROPERTIES LABELS cli TIMEOUT 300 COST 20)

# names with quotes, spaces, $(...) and newlines reach no shell and no gnuplot command (issue 17)
add_test(NAME cli.hostile_names_run_no_command
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/hostile_names.sh $<TARGET_FILE:xplore> ${CMAKE_CURRENT_SOURCE_DIR}/data/tiny.toml
          ${CMAKE_CURRENT_BINARY_DIR}/hostile_names)
set_tests_properties(cli.hostile_names_run_no_command PROPERTIES LABELS cli TIMEOUT 120)
