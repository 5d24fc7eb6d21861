# SPDX-License-Identifier: MIT
# libxplore_sdk (interfaces, spaces, layers, replay, archives) and the conformance suites.
add_library(xplore_sdk SHARED
  src/action_noise.cc
  src/archive.cc
  src/batch.cc
  src/env.cc
  src/episode_guard.cc
  src/explorer.cc
  src/metrics.cc
  src/params.cc
  src/plugin.cc
  src/replay.cc
  src/rng.cc
  src/space.cc
  src/stats.cc
  src/bonus/rnd.cc
  src/nn/cem.cc
  src/nn/cem_blocks.cc
  src/nn/cem_blocks_avx.cc
  src/nn/conv.cc
  src/nn/elites.cc
  src/nn/gemm.cc
  src/nn/gemm_avx2.cc
  src/nn/gemm_avx512.cc
  src/nn/gemm_eigen.cc
  src/nn/isa.cc
  src/nn/parallel.cc
  src/nn/mlp.cc
  src/nn/optim.cc
)
add_library(xplore::sdk ALIAS xplore_sdk)
# The ISA kernels are compiled for AVX2 or AVX-512 by a `#pragma GCC target` that holds to
# the end of its translation unit: each stays a file of its own in a unity build, so no
# other source is compiled for an instruction set the CPU may lack.
set_source_files_properties(src/nn/gemm_avx2.cc src/nn/gemm_avx512.cc PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
# CEM's sampling blocks on Eigen's AVX packets: Eigen picks its packets from the compiler's
# flags, not from a pragma, so this file alone gets them (no FMA: Eigen's multiply-adds stay
# a multiply and an add, as in the SSE2 compilation, so both give the same bits).
set_source_files_properties(src/nn/cem_blocks_avx.cc PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON
  COMPILE_OPTIONS "-mavx2;-mno-fma")
target_include_directories(xplore_sdk PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(xplore_sdk PRIVATE Eigen3::Eigen Threads::Threads ZLIB::ZLIB)
set_target_properties(xplore_sdk PROPERTIES
  OUTPUT_NAME xplore_sdk
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}
  EXPORT_NAME sdk)

# The abstract GoogleTest suites every component must pass (DESIGN.md, Tests).
# Static, so each program that runs the suites holds exactly one copy of GoogleTest
# (Debian ships gtest as a static library only).
add_library(xplore_conformance STATIC
  src/testing/env_conformance.cc
  src/testing/learner_conformance.cc
  src/testing/explorer_conformance.cc
  src/testing/cases.cc
)
add_library(xplore::conformance ALIAS xplore_conformance)
target_link_libraries(xplore_conformance PUBLIC xplore_sdk GTest::gtest)
xplore_cold_code(xplore_conformance)
set_target_properties(xplore_conformance PROPERTIES EXPORT_NAME conformance)

install(TARGETS xplore_sdk xplore_conformance EXPORT xploreTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/xplore DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
