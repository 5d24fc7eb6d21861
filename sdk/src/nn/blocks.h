// SPDX-License-Identifier: MIT
// Element-wise work on aligned fixed-size blocks of Eigen arrays (internal to
// libxplore_sdk). Every element of a buffer goes through the same code whatever the
// buffer's address: over an unaligned buffer Eigen would peel a head and tail into scalar
// code, whose rounding differs from the packet code's for some functions. And the same
// bits on every CPU: the library is compiled for baseline x86-64 (Eigen's SSE2 packets, no
// FMA), and square roots are the correctly rounded ones (sqrt_exact), never Eigen's fast
// one, which starts from the CPU's approximate reciprocal square root (rsqrtps), whose bits
// differ between CPU makers.
#pragma once

#include "eigen_core.h"

#include <cmath>
#include <cstddef>

namespace xplore::nn::detail {

constexpr std::size_t kBlock = 64;
using Block = Eigen::Array<float, kBlock, 1>;

// the correctly rounded square root of every element (sqrtps: the compiler vectorises the
// loop, -fno-math-errno)
inline Block sqrt_exact(const Block& x) {
  Block r;
  for (std::size_t i = 0; i < kBlock; ++i) r[static_cast<Eigen::Index>(i)] = std::sqrt(x[static_cast<Eigen::Index>(i)]);
  return r;
}

}  // namespace xplore::nn::detail
