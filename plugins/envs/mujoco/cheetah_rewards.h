// SPDX-License-Identifier: MIT
// The per-step rewards of the three cheetah tasks, as pure functions of the torso's x.
#pragma once

#include <cmath>
#include <span>

namespace xplore::mujoco {

// HalfCheetah-v2: forward velocity of the root over one env step minus 0.1 |a|^2.
inline double run_reward(double x_before, double x_after, double dt, std::span<const float> action) {
  double ctrl_cost = 0.0;
  for (float a : action) ctrl_cost += static_cast<double>(a) * a;
  return (x_after - x_before) / dt - 0.1 * ctrl_cost;
}

// SparseHalfCheetah: 1 while x is strictly beyond goal_x (|x| when symmetric), else 0.
inline double sparse_reward(double x, double goal_x, bool symmetric) {
  return (symmetric ? std::abs(x) : x) > goal_x ? 1.0 : 0.0;
}

// LocalMaxEscape: 100 once x >= 5; else 0 inside the band |x| <= 1 and -1 outside it.
inline double local_max_escape_reward(double x) {
  if (x >= 5.0) return 100.0;
  return std::abs(x) <= 1.0 ? 0.0 : -1.0;
}

}  // namespace xplore::mujoco
