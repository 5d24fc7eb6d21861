# SPDX-License-Identifier: MIT
# The Bullet cheetah tasks as drop-in replacements: every cheetah experiment manifest runs
# with its env id switched to bullet/ (the ci/ variants as they are, the long ones cut short).
if(TARGET bullet AND TARGET td3_cem AND TARGET epsilon_greedy)
  add_test(NAME experiment.bullet_variants
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bullet_variants.sh $<TARGET_FILE:xplore> ${PROJECT_SOURCE_DIR}/experiments
            ${CMAKE_CURRENT_BINARY_DIR}/variants)
  set_tests_properties(experiment.bullet_variants PROPERTIES LABELS experiment TIMEOUT 600)
endif()

# a policy trained on mujoco/HalfCheetah-v2 (30k steps), evaluated in both engines: prints
# the return ratio bullet/mujoco
if(TARGET bullet AND TARGET mujoco AND TARGET td3_cem AND TARGET epsilon_greedy)
  add_test(NAME experiment.bullet_transfer
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/transfer.sh $<TARGET_FILE:xplore> ${PROJECT_SOURCE_DIR}/experiments
            ${CMAKE_CURRENT_BINARY_DIR}/transfer)
  set_tests_properties(experiment.bullet_transfer PROPERTIES LABELS experiment TIMEOUT 600 COST 50)
endif()
