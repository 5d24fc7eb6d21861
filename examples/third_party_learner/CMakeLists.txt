# SPDX-License-Identifier: MIT
# A third-party learner built outside the Xplore tree, against an installed SDK:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=/path/to/xplore/prefix && cmake --build build
cmake_minimum_required(VERSION 3.25)
project(mlp_dqn_learner LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(xplore 0.1 REQUIRED)

xplore_add_plugin(mlp_dqn SOURCES mlp_dqn.cc)
set_target_properties(mlp_dqn PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

enable_testing()
xplore_add_conformance_tests(mlp_dqn)
