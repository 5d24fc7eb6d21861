# SPDX-License-Identifier: MIT
# The QXplore paper's extrapolation figure, on the SDK's layers. Builds in the Xplore tree
# (top-level CMakeLists.txt adds this folder) or on its own against an installed SDK:
#   cmake -S examples/extrapolation -B /tmp/extrap -DCMAKE_PREFIX_PATH=/path/to/xplore/prefix
cmake_minimum_required(VERSION 3.25)
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  project(xplore_extrapolation LANGUAGES CXX)
  set(CMAKE_CXX_STANDARD 20)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  if(NOT CMAKE_BUILD_TYPE)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
  endif()
  find_package(xplore 0.1 REQUIRED)
  enable_testing()
  set(XPLORE_BUILD_TESTS ON)
endif()

add_executable(extrapolation extrapolation.cc)
target_link_libraries(extrapolation PRIVATE xplore::sdk)

# two seeds into a scratch folder: both reach MSE < 1e-7 within the cap, the CSV and PNG
# are whole, and |output| off the training intervals exceeds |output| on them
if(XPLORE_BUILD_TESTS)
  add_test(NAME example.extrapolation
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check.sh $<TARGET_FILE:extrapolation> ${CMAKE_CURRENT_BINARY_DIR}/extrapolation_test)
  set_tests_properties(example.extrapolation PROPERTIES LABELS example TIMEOUT 300)
endif()
