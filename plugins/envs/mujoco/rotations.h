// SPDX-License-Identifier: MIT
// Euler angles of a rotation matrix in the convention of Gym's robotics rotations module.
#pragma once

#include <cmath>

namespace xplore::mujoco {

// Writes (a, b, c) with R = Rx(a) Ry(b) Rz(c) for a row-major 3x3 matrix R (MuJoCo's
// xmat layout); at the gimbal lock (cos b = 0) a is 0 and c takes the whole turn.
inline void euler_xyz(const double* r, double* out) {
  const double cy = std::sqrt(r[8] * r[8] + r[5] * r[5]);  // |cos b|
  if (cy > 1e-12) {
    out[0] = std::atan2(-r[5], r[8]);
    out[1] = std::atan2(r[2], cy);
    out[2] = std::atan2(-r[1], r[0]);
  } else {
    out[0] = 0.0;
    out[1] = std::atan2(r[2], cy);
    out[2] = std::atan2(r[3], r[4]);
  }
}

}  // namespace xplore::mujoco
