# SPDX-License-Identifier: MIT
# A third-party env built outside the Xplore tree, against an installed SDK:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=/path/to/xplore/prefix && cmake --build build
cmake_minimum_required(VERSION 3.25)
project(river_swim_env LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(xplore 0.1 REQUIRED)

xplore_add_plugin(river_swim SOURCES river_swim.cc)
set_target_properties(river_swim PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

enable_testing()
xplore_add_conformance_tests(river_swim)
