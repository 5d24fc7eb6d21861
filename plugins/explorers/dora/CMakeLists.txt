# SPDX-License-Identifier: MIT
# The dora-v1 explorer plugin.
xplore_add_plugin(dora SOURCES
  plugin.cc
  dora_explorer.cc
)
xplore_add_conformance_tests(dora)
