# SPDX-License-Identifier: MIT
# The epsilon_greedy-v1 explorer plugin.
xplore_add_plugin(epsilon_greedy SOURCES
  plugin.cc
  epsilon_greedy.cc)
xplore_add_conformance_tests(epsilon_greedy)
