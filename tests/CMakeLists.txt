# SPDX-License-Identifier: MIT
# The test suite: unit tests, loader fixtures, conformance, CLI and learning checks.
include(GoogleTest)

# A test of more than about 20 s carries a COST, its seconds on a 2-core machine: CTest
# starts the costliest first. A fresh build folder (CI's clean clone) has no timings of its
# own to order by, and in the order of definition the sanitizer build's nn_bench run (97 s
# there) started last, and the suite waited on it alone at the end. Once a folder
# has run its tests, CTest orders by what it measured.

# A test program's own code is cold code (CMakeLists.txt: xplore_cold_code): the code it
# tests comes from the SDK's and the plugins' own targets at the build's level. Instrumented,
# minatar_test's unit compiles 2.9 times faster at -O0 than at -O1 (17 against 49 CPU-s).
# nn_gemm_test keeps -O1 in every build: its own code computes the reference products,
# whose loops took 4.5 times longer at -O0 under ASan (the GemmPaths and Gemm cases: 12 s
# of test time -> 54 s). Not for the benchmarks (tests/bench) or the machine-code check's
# fixture (tests/isa).
function(xplore_test_program target)
  if(target STREQUAL nn_gemm_test)
    target_compile_options(${target} PRIVATE $<$<CONFIG:Release,RelWithDebInfo>:-O1>)
  else()
    xplore_cold_code(${target})
  endif()
endfunction()

# unit tests of the SDK and of first-party components, linked directly against sources
file(GLOB unit_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*_test.cc)
foreach(src ${unit_sources})
  get_filename_component(name ${src} NAME_WE)
  # tests of a plugin left out of the build are left out too
  set(excluded FALSE)
  foreach(plugin ${XPLORE_EXCLUDE_PLUGINS})
    if(name MATCHES "^${plugin}_")
      set(excluded TRUE)
    endif()
  endforeach()
  if(excluded OR (name MATCHES "^mujoco_" AND NOT TARGET mujoco::mujoco))
    continue()
  endif()
  if(NOT XPLORE_UNIT_TESTS AND NOT name MATCHES "^(mujoco_|bullet_|td3_cem_test$|ddqn_test$)")
    continue()
  endif()
  add_executable(${name} ${src})
  xplore_test_program(${name})
  target_link_libraries(${name} PRIVATE xplore_sdk GTest::gtest GTest::gtest_main Eigen3::Eigen)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/plugins ${PROJECT_SOURCE_DIR}/tests)
  # a test of a first-party plugin links that plugin's components (the objects its .so is
  # made of, compiled once: xplore_add_plugin) and compiles its entry point in
  foreach(plugin envs/classic envs/minatar envs/mujoco envs/bullet learners/td3_cem learners/ddqn explorers/epsilon_greedy explorers/rnd explorers/dora explorers/qxplore)
    get_filename_component(plugin_name ${plugin} NAME)
    if(name MATCHES "^${plugin_name}" OR (plugin_name STREQUAL "classic" AND name MATCHES "^classic_"))
      target_link_libraries(${name} PRIVATE ${plugin_name}_components)
      target_sources(${name} PRIVATE ${PROJECT_SOURCE_DIR}/plugins/${plugin}/plugin.cc)
      target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/plugins/${plugin})
      # the cross-engine checks run the MuJoCo cheetah beside Bullet's: its components, less
      # its registration
      if(plugin_name STREQUAL "bullet" AND TARGET mujoco_components)
        target_link_libraries(${name} PRIVATE mujoco_components)
        target_compile_definitions(${name} PRIVATE XPLORE_WITH_MUJOCO)
      endif()
    endif()
  endforeach()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
endforeach()
# the layers once more on the baseline path (Eigen's kernel), whatever this CPU has
foreach(name IN ITEMS nn_gemm_test nn_mlp_test nn_cem_test nn_conv_test nn_optim_test)
  if(TARGET ${name})
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_PREFIX "baseline_isa."
                         PROPERTIES LABELS unit ENVIRONMENT XPLORE_ISA=baseline)
  endif()
endforeach()

add_subdirectory(kernel)
add_subdirectory(loader)
add_subdirectory(cli)
add_subdirectory(learning)
add_subdirectory(third_party)
add_subdirectory(resume)
add_subdirectory(isa)
add_subdirectory(render)
add_subdirectory(sweep)
add_subdirectory(slurm)
add_subdirectory(packages)
add_subdirectory(faults)
add_subdirectory(long)
add_subdirectory(experiments)
add_subdirectory(bullet)
add_subdirectory(bench)
add_subdirectory(python)
