# SPDX-License-Identifier: MIT
# The qxplore-v1 explorer plugin.
xplore_add_plugin(qxplore SOURCES
  plugin.cc
  qxplore.cc
  config.cc
  mixing.cc
  intrinsic.cc
  learner_td.cc
  reward_prediction.cc
  rnd_error.cc
  value_td.cc
  aux_net.cc
  encode.cc
  episode_stats.cc)
xplore_add_conformance_tests(qxplore)
