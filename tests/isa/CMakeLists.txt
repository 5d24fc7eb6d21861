# SPDX-License-Identifier: MIT
# The same numbers on every instruction set, thread count and build (issue 18): short runs
# of TD3-CEM, QXplore and DDQN under XPLORE_ISA=avx512 (where the CPU has it) and avx2 at
# 1, 2 and 3 threads, bit for bit, and the baseline path against itself. A build configured
# with XPLORE_COMPARE_WITH=<another build's xplore> (the sanitizer build of
# packaging/test.sh: RelWithDebInfo, -O1) also checks its runs against that build's.
set(XPLORE_COMPARE_WITH "" CACHE FILEPATH "Another build's xplore whose runs this build's must match bit for bit")
function(xplore_same_numbers_case name)
  set(args ${PROJECT_SOURCE_DIR}/tests/cli/data/tiny.toml --set trainer.eval_every=400 ${ARGN})
  add_test(NAME isa.same_numbers_${name}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/same_numbers.sh $<TARGET_FILE:xplore> ${CMAKE_CURRENT_BINARY_DIR}/${name} ${args})
  set_tests_properties(isa.same_numbers_${name} PROPERTIES LABELS isa TIMEOUT 600 COST 20)
  if(XPLORE_COMPARE_WITH)
    add_test(NAME isa.same_numbers_as_other_build_${name}
      COMMAND ${CMAKE_COMMAND} -E env OTHER_XPLORE=$<TARGET_FILE:xplore>
              ${CMAKE_CURRENT_SOURCE_DIR}/same_numbers.sh ${XPLORE_COMPARE_WITH} ${CMAKE_CURRENT_BINARY_DIR}/other_${name}
              ${args})
    set_tests_properties(isa.same_numbers_as_other_build_${name} PROPERTIES LABELS isa TIMEOUT 900 COST 30)
  endif()
endfunction()
# long enough for the networks to move well away from their start (four evaluations), short
# enough that all the runs of a case take under 15 s on 2 cores
set(pendulum --set trainer.total_steps=1200 --set learner.hidden=64)
xplore_same_numbers_case(td3_cem ${pendulum})
xplore_same_numbers_case(qxplore ${pendulum} "--set" "explorer={ id = \"qxplore-v1\" }")
xplore_same_numbers_case(ddqn_minatar_breakout --set env.id=minatar/Breakout-v0 --set trainer.total_steps=1600
  --set trainer.batch_size=32 "--set" "learner={ id = \"ddqn-v1\", hidden = 32, conv_filters = 8 }"
  "--set" "explorer={ id = \"epsilon_greedy-v1\", decay_steps = 1000 }")

# Only the ISA kernels use wide vectors: the SDK, the command line and every plugin are
# baseline x86-64 code, whatever batches a unity build makes (a leaked `#pragma GCC target`
# would make an AVX2-only or SSE2-only CPU fault on the next file's code)
# (lib/: the SDK, every plugin, the gymnasium host)
add_test(NAME isa.only_the_kernels_use_wide_vectors
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/baseline_code.sh $<TARGET_FILE:xplore> ${CMAKE_BINARY_DIR}/lib)
set_tests_properties(isa.only_the_kernels_use_wide_vectors PROPERTIES LABELS isa TIMEOUT 120)
# ... and the check refuses a library where a target pragma leaked into a plain function
add_library(isa_pragma_leak_fixture SHARED pragma_leak_fixture.cc)
set_target_properties(isa_pragma_leak_fixture PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
add_test(NAME selftest.baseline_code_refuses_a_leaked_target
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/baseline_code.sh $<TARGET_FILE:isa_pragma_leak_fixture>)
set_tests_properties(selftest.baseline_code_refuses_a_leaked_target PROPERTIES LABELS selftest TIMEOUT 60
  PASS_REGULAR_EXPRESSION "FAIL: .*use wide vector registers or AVX instructions:.*ymm.*xplore_fixture_scale")
add_test(NAME selftest.baseline_code_refuses_avx_on_narrow_registers
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/baseline_code.sh $<TARGET_FILE:isa_pragma_leak_fixture>)
set_tests_properties(selftest.baseline_code_refuses_avx_on_narrow_registers PROPERTIES LABELS selftest TIMEOUT 60
  PASS_REGULAR_EXPRESSION "avx <xplore_fixture_add>")
