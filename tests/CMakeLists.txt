# The test suite: unit tests, loader fixtures, conformance, CLI and learning checks.
include(GoogleTest)

# unit tests of the SDK and of first-party components, linked directly against sources
file(GLOB unit_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*_test.cc)
foreach(src ${unit_sources})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE xplore_sdk GTest::gtest GTest::gtest_main Eigen3::Eigen)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/plugins)
  # a test of a first-party plugin compiles that plugin's component sources in
  foreach(plugin envs/classic learners/td3_cem explorers/epsilon_greedy)
    get_filename_component(plugin_name ${plugin} NAME)
    if(name MATCHES "^${plugin_name}" OR (plugin_name STREQUAL "classic" AND name MATCHES "^classic_"))
      file(GLOB plugin_sources ${PROJECT_SOURCE_DIR}/plugins/${plugin}/*.cc)
      target_sources(${name} PRIVATE ${plugin_sources})
      target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/plugins/${plugin})
    endif()
  endforeach()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
endforeach()

add_subdirectory(loader)
add_subdirectory(cli)
add_subdirectory(learning)
add_subdirectory(third_party)
