# SPDX-License-Identifier: MIT
# Loader tests over deliberately broken plugin fixtures.
set(fixture_dir ${CMAKE_BINARY_DIR}/tests/fixture_plugins)

function(add_fixture name)
  add_library(${name} MODULE fixtures/${name}.cc)
  target_link_libraries(${name} PRIVATE xplore_sdk)
  set_target_properties(${name} PROPERTIES PREFIX "" OUTPUT_NAME fixture_${name}
    LIBRARY_OUTPUT_DIRECTORY ${fixture_dir} CXX_VISIBILITY_PRESET hidden)
  set(fixture_targets ${fixture_targets} ${name} PARENT_SCOPE)
endfunction()

set(fixture_targets)
add_fixture(good)
add_fixture(no_entry_point)
add_fixture(wrong_abi)
add_fixture(wrong_sdk)
add_fixture(wrong_toolchain)
add_fixture(throwing_factory)
add_fixture(throwing_registration)
add_fixture(duplicate_id)
add_fixture(nonconforming_env)

# a file named like a plugin that is not a shared library at all
add_custom_command(OUTPUT ${fixture_dir}/fixture_not_a_library.so
  COMMAND ${CMAKE_COMMAND} -E make_directory ${fixture_dir}
  COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/fixtures/not_a_library.txt ${fixture_dir}/fixture_not_a_library.so
  DEPENDS fixtures/not_a_library.txt)
add_custom_target(fixture_not_a_library ALL DEPENDS ${fixture_dir}/fixture_not_a_library.so)

add_executable(loader_test loader_test.cc)
xplore_test_program(loader_test)
target_link_libraries(loader_test PRIVATE xplore_kernel GTest::gtest GTest::gtest_main)
target_compile_definitions(loader_test PRIVATE XPLORE_FIXTURE_DIR="${fixture_dir}")
add_dependencies(loader_test ${fixture_targets} fixture_not_a_library)
gtest_discover_tests(loader_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS loader)
