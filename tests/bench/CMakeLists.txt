# SPDX-License-Identifier: MIT
# Google Benchmark programs: one executable per *_bench.cc. CTest never times them; one
# test below only runs nn_bench's workloads briefly, for the sanitizers.
find_package(benchmark QUIET)
if(NOT benchmark_FOUND)
  message(STATUS "xplore: Google Benchmark (libbenchmark-dev) not found; tests/bench is not built")
  return()
endif()

# the MuJoCo plugin against a raw mj_step loop on the same model
if(TARGET mujoco AND TARGET mujoco::mujoco)
  add_executable(mujoco_bench mujoco_bench.cc)
  target_link_libraries(mujoco_bench PRIVATE xplore::sdk mujoco::mujoco benchmark::benchmark ${CMAKE_DL_LIBS})
  target_compile_definitions(mujoco_bench PRIVATE XPLORE_MUJOCO_PLUGIN="$<TARGET_FILE:mujoco>")
  add_dependencies(mujoco_bench mujoco)
endif()

# the Bullet cheetah against the MuJoCo cheetah, both through their plugins
if(TARGET bullet AND TARGET mujoco)
  add_executable(bullet_bench bullet_bench.cc)
  target_link_libraries(bullet_bench PRIVATE xplore::sdk benchmark::benchmark ${CMAKE_DL_LIBS})
  target_compile_definitions(bullet_bench PRIVATE XPLORE_MUJOCO_PLUGIN="$<TARGET_FILE:mujoco>"
                                                  XPLORE_BULLET_PLUGIN="$<TARGET_FILE:bullet>")
  add_dependencies(bullet_bench mujoco bullet)
endif()

# checkpoint size and write time for a full 1M-transition stream
add_executable(checkpoint_bench checkpoint_bench.cc)
target_link_libraries(checkpoint_bench PRIVATE xplore_kernel benchmark::benchmark)

# FLOP/s of the SDK's convolution and of MinAtar's Q-network, against the measured FMA peak
add_executable(conv_bench conv_bench.cc)
target_link_libraries(conv_bench PRIVATE xplore::sdk benchmark::benchmark)

# the QXplore/TD3-CEM hot path: network steps, CEM, and whole iterations through the kernel
# and the plugins of this build, against the measured FMA peak (compare_pytorch.sh runs the
# PyTorch peer beside it)
if(TARGET mujoco AND TARGET td3_cem AND TARGET qxplore)
  add_executable(nn_bench nn_bench.cc)
  target_link_libraries(nn_bench PRIVATE xplore_kernel benchmark::benchmark)
  target_compile_definitions(nn_bench PRIVATE XPLORE_PLUGIN_DIR="${XPLORE_PLUGIN_OUTPUT_DIR}"
                                              XPLORE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(nn_bench mujoco td3_cem qxplore)
endif()

# Every nn_bench workload, briefly, at 1, 2 and 3 threads on every instruction set this CPU
# has (issue 17: the heap corruption one nn_bench run once hit). Cheap in a Release build;
# the point is the sanitizer build of packaging/test.sh, which runs it under ASan + UBSan.
if(TARGET nn_bench)
  add_test(NAME bench.nn_bench_every_workload_and_isa
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/every_workload.sh $<TARGET_FILE:nn_bench>)
  set_tests_properties(bench.nn_bench_every_workload_and_isa PROPERTIES LABELS bench TIMEOUT 900 COST 100)
endif()
