# SPDX-License-Identifier: MIT
# libFuzzer targets (issue 9): the manifest loader (fuzz_manifest) and the checkpoint reader
# (fuzz_archive). They are built with clang and -fsanitize=fuzzer,address,undefined, so not
# in this (g++) build: project/ is a small CMake project of its own, configured and built as
# an external project when clang with libFuzzer is there, and left out (with a message)
# when it is not. Each test replays regressions/<target>/ (every crash found, kept) and then
# fuzzes for XPLORE_FUZZ_SECONDS from corpus/<target>/ and the inputs of earlier runs.
set(XPLORE_FUZZ_SECONDS 30 CACHE STRING "seconds each fuzz target runs in the test suite")
find_program(XPLORE_FUZZ_CXX NAMES clang++-14 clang++ DOC "clang with libFuzzer, for tests/fuzz")
if(XPLORE_FUZZ_CXX AND NOT DEFINED CACHE{XPLORE_FUZZ_WORKS})
  # libFuzzer (libclang-rt-14-dev) is there when a trivial fuzz target links
  set(probe ${CMAKE_CURRENT_BINARY_DIR}/probe)
  file(WRITE ${probe}/probe.cc "#include <cstddef>\n#include <cstdint>\n"
       "extern \"C\" int LLVMFuzzerTestOneInput(const std::uint8_t*, std::size_t) { return 0; }\n")
  execute_process(COMMAND ${XPLORE_FUZZ_CXX} -fsanitize=fuzzer,address,undefined ${probe}/probe.cc -o ${probe}/probe
                  RESULT_VARIABLE probe_result OUTPUT_QUIET ERROR_QUIET)
  if(probe_result EQUAL 0)
    set(XPLORE_FUZZ_WORKS ON CACHE INTERNAL "")
  else()
    set(XPLORE_FUZZ_WORKS OFF CACHE INTERNAL "")
  endif()
endif()
if(NOT XPLORE_FUZZ_WORKS)
  message(STATUS "fuzz: no clang++ with libFuzzer (clang-14, libclang-rt-14-dev); the fuzz targets are left out")
  return()
endif()
message(STATUS "fuzz: libFuzzer targets built with ${XPLORE_FUZZ_CXX}")

include(ExternalProject)
set(fuzz_build ${CMAKE_CURRENT_BINARY_DIR}/project)
ExternalProject_Add(xplore_fuzz
  SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/project
  BINARY_DIR ${fuzz_build}
  CMAKE_ARGS -DCMAKE_CXX_COMPILER=${XPLORE_FUZZ_CXX} -DXPLORE_ROOT=${PROJECT_SOURCE_DIR}
  # one compiler at a time: it runs beside the main build's own jobs
  BUILD_COMMAND ${CMAKE_COMMAND} --build ${fuzz_build} -j 1
  BUILD_ALWAYS ON
  INSTALL_COMMAND ""
  BUILD_BYPRODUCTS ${fuzz_build}/fuzz_manifest ${fuzz_build}/fuzz_archive)

foreach(target manifest archive)
  add_test(NAME fuzz.${target}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.sh ${fuzz_build}/fuzz_${target} ${CMAKE_CURRENT_SOURCE_DIR} ${target}
            ${CMAKE_CURRENT_BINARY_DIR}/work/${target} ${XPLORE_FUZZ_SECONDS})
  math(EXPR limit "${XPLORE_FUZZ_SECONDS} + 180")
  set_tests_properties(fuzz.${target} PROPERTIES LABELS fuzz TIMEOUT ${limit} COST 30)
endforeach()
