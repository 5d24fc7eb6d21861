# SPDX-License-Identifier: MIT
# The classic control envs plugin: Pendulum-v1, MountainCarContinuous-v0, CartPole-v1, DeepSea-v0.
xplore_add_plugin(classic SOURCES
  plugin.cc
  pendulum.cc
  mountain_car_continuous.cc
  cartpole.cc
  deep_sea.cc)
xplore_add_conformance_tests(classic)
