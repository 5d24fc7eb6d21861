# SPDX-License-Identifier: MIT
# The MinAtar games plugin: Breakout, Freeway, Asterix, Seaquest and Space Invaders on a 10x10 grid.
xplore_add_plugin(minatar SOURCES
  plugin.cc
  game_env.cc
  breakout.cc
  freeway.cc
  asterix.cc
  seaquest.cc
  space_invaders.cc)
xplore_add_conformance_tests(minatar)
