# Google Benchmark programs: one executable per *_bench.cc, never run by CTest.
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
