# SPDX-License-Identifier: MIT
# td3_cem: TD3 with a CEM (or actor) policy, one learner component (td3_cem-v1).
xplore_add_plugin(td3_cem SOURCES td3_cem.cc plugin.cc)
xplore_add_conformance_tests(td3_cem)
