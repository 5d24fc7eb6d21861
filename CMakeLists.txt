# SPDX-License-Identifier: MIT
# Xplore: a plugin platform for exploration research in deep RL.
cmake_minimum_required(VERSION 3.25)
project(xplore VERSION 0.1.0 DESCRIPTION "Exploration research platform for deep RL" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# A unity build unless told otherwise (-DCMAKE_UNITY_BUILD=OFF): each target's sources
# compile in batches, so Eigen's, toml++'s, Boost's and GoogleTest's headers are parsed
# once a batch, not once a file. From clean on 2 cores, in one session: 7.6 min against
# 11.2 (12.3 against 18.7 CPU-minutes). The ISA kernels stay files of their own
# (sdk/CMakeLists.txt), and isa.only_the_kernels_use_wide_vectors checks the machine code.
# The bits of a run are the same either way (the isa.same_numbers checks).
if(NOT DEFINED CMAKE_UNITY_BUILD)
  set(CMAKE_UNITY_BUILD ON)
endif()
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(XPLORE_BUILD_TESTS "Build the test suite" ON)
# OFF: of tests/unit only the programs no sanitizer build runs (the physics engines' and
# the two learners', whose learning cases run in Release only): packaging/test.sh builds
# and runs the rest once, under AddressSanitizer and UBSan, when its sanitizer step runs
option(XPLORE_UNIT_TESTS "Build every unit test program (tests/unit)" ON)
# the Python package (kernel/python) and the gymnasium env plugin, which need a Python with
# nanobind and Gymnasium (packaging/python_env.sh makes one)
option(XPLORE_PYTHON "Build the Python package and the gymnasium plugin" ON)

include(GNUInstallDirs)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(tomlplusplus REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)
find_package(GTest REQUIRED)
# what the kernel writes with: PNG (libpng), GIF (giflib), SHA-256 (Nettle); zlib's CRC-32
# in the SDK's checkpoints
find_package(ZLIB REQUIRED)
find_package(PNG REQUIRED)
find_package(GIF 5 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(nettle REQUIRED IMPORTED_TARGET nettle)

# Where built binaries land, laid out like the install prefix so the kernel finds its
# plugins the same way in both: bin/xplore and lib/xplore/plugins/*.so.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(XPLORE_PLUGIN_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/xplore/plugins)
# the package config (find_package(xplore)); `xplore new` looks for it to name the prefix
set(XPLORE_CMAKE_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/xplore)
set(XPLORE_PLUGIN_OUTPUT_DIR ${CMAKE_BINARY_DIR}/${XPLORE_PLUGIN_INSTALL_DIR})
set(CMAKE_BUILD_RPATH_USE_ORIGIN ON)
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

add_compile_options(-Wall -Wextra -Wno-unused-parameter)
# One build for every x86-64: compiled for the baseline instruction set, the SDK's matrix
# products carry AVX-512 and AVX2 kernels of their own and pick one at run time
# (xplore/nn/isa.h). No contraction of a * b + c into an FMA the compiler may or may not
# make: the same sources give the same bits under every optimisation level. And no errno
# from the maths functions, which nothing reads, so a loop of square roots vectorises.
add_compile_options(-ffp-contract=off -fno-math-errno)

include(sdk/cmake/XploreHelpers.cmake)

# Code whose own speed does not matter compiles at XPLORE_COLD_CODE_OPTIMIZE (-O1) in the
# optimised builds, and at -O0 in packaging/test.sh's sanitizer builds: the command line's
# parsing and dispatch (kernel/: `xplore`), the conformance harness (sdk/) and the test
# programs' own code (tests/). What they drive - the SDK, the kernel's library, the
# plugins - keeps the build's level, and the bits are the same at any level (no
# contraction, no -ffast-math: above). xplore's command line, one unity file of CLI11's
# templates, took 47.5 CPU-s at -O3 against 21.5 at -O1; a test program's unit 16.5 against 9.9.
set(XPLORE_COLD_CODE_OPTIMIZE -O1 CACHE STRING
    "the optimisation flag, in Release and RelWithDebInfo builds, of the command line, the conformance harness and the test programs")
function(xplore_cold_code target)
  target_compile_options(${target} PRIVATE $<$<CONFIG:Release,RelWithDebInfo>:${XPLORE_COLD_CODE_OPTIMIZE}>)
endfunction()

enable_testing()
# the libFuzzer targets before everything: their build (a clang project of its own, one
# compiler at a time beside the main build's jobs) is the longest single step, and ninja
# starts ready steps in the order build.ninja lists them; listed last, it ran alone for
# its final 80 s while the other core idled
if(XPLORE_BUILD_TESTS)
  add_subdirectory(tests/fuzz)
endif()
add_subdirectory(sdk)
add_subdirectory(kernel)
add_subdirectory(plugins)
add_subdirectory(examples/extrapolation)
if(XPLORE_BUILD_TESTS)
  add_subdirectory(tests)
endif()
add_subdirectory(packaging)
