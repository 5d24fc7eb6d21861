# SPDX-License-Identifier: MIT
# Plugin faults: a test plugin injects them into a real run; the kernel must name them,
# keep the last checkpoint resumable, and honour trainer.on_nan.
set(fault_dir ${CMAKE_BINARY_DIR}/tests/fault_plugins)
# a test plugin: xplore_<output>.so in fault_dir, built from one source
function(xplore_fault_plugin target source output)
  add_library(${target} MODULE ${source})
  target_link_libraries(${target} PRIVATE xplore_sdk)
  set_target_properties(${target} PROPERTIES PREFIX "" OUTPUT_NAME xplore_${output}
    LIBRARY_OUTPUT_DIRECTORY ${fault_dir} CXX_VISIBILITY_PRESET hidden)
endfunction()

xplore_fault_plugin(faulty_env faulty_env.cc faulty)

add_test(NAME faults.injected_faults_are_named_and_resumable
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/faults.sh $<TARGET_FILE:xplore> ${fault_dir}
          ${CMAKE_CURRENT_SOURCE_DIR}/faulty.toml ${CMAKE_CURRENT_BINARY_DIR}/work)
set_tests_properties(faults.injected_faults_are_named_and_resumable PROPERTIES LABELS faults TIMEOUT 300)

# faults of learners and explorers (issue 17): each named as the fault of the component
# that made it, the checkpoints left as they were, and a resume without the fault reaching
# the metrics of a run that never failed
xplore_fault_plugin(faulty_agents faulty_agents.cc faulty_agents)
add_test(NAME faults.learner_and_explorer_faults_are_theirs
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/agent_faults.sh $<TARGET_FILE:xplore> ${fault_dir}
          ${CMAKE_CURRENT_SOURCE_DIR}/faulty_agents.toml ${CMAKE_CURRENT_BINARY_DIR}/agents)
set_tests_properties(faults.learner_and_explorer_faults_are_theirs PROPERTIES LABELS faults TIMEOUT 300)

# the conformance suites fail a learner whose update learns nothing, one whose TD error
# bootstraps from the next state at terminal transitions, and an explorer whose make_batch
# writes nothing (issue 17, item 6: the first and last passed before), and pass the same
# components without the fault
add_test(NAME selftest.conformance_suites_catch_idle_components
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/conformance_catches.sh $<TARGET_FILE:xplore> ${fault_dir}
          ${CMAKE_CURRENT_BINARY_DIR}/conformance)
set_tests_properties(selftest.conformance_suites_catch_idle_components PROPERTIES LABELS selftest TIMEOUT 120)
