# SPDX-License-Identifier: MIT
# The rnd-v1 explorer plugin (its novelty module, xplore/bonus/rnd.h, is in the SDK).
xplore_add_plugin(rnd SOURCES
  plugin.cc
  rnd_explorer.cc
)
xplore_add_conformance_tests(rnd)
