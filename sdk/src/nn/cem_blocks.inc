// SPDX-License-Identifier: MIT
// The body of CEM's sampling blocks (cem_blocks.h), included by cem_blocks.cc and
// cem_blocks_avx.cc, each compiled for its instruction set, with CEM_BLOCKS_NAMESPACE (the
// functions' own namespace) and CEM_BLOCKS_ALIGNMENT (Eigen's alignment of the blocks)
// set. Distinct namespaces and Eigen types keep the two compilations' functions and
// Eigen's templates apart at link time: neither can stand in for the other.
#include "cem_blocks.h"

#include "eigen_core.h"

// No templates or inline functions of the standard library or the SDK's headers below
// (plain loops and compiler builtins instead; so blocks.h's Block and sqrt_exact, which the
// SDK's other element-wise code uses, are written out here again): an inline function compiled here for AVX2
// could be the copy the linker keeps for the whole library; tests/isa/baseline_code.sh
// (isa.only_the_kernels_use_wide_vectors) finds any such AVX code outside the kernels.
namespace xplore::nn::detail::CEM_BLOCKS_NAMESPACE {
namespace {

constexpr std::size_t kBlock = 64;
// Eigen's transcendental functions run on aligned fixed-size blocks only, so every element
// takes the packet path: over an unaligned buffer Eigen would peel a head and tail into
// scalar code with different rounding, and results would depend on buffer addresses.
using View = Eigen::Map<Eigen::Array<float, kBlock, 1>, CEM_BLOCKS_ALIGNMENT>;
struct alignas(64) Floats {
  float v[kBlock];
  View view() { return View(v); }
};

void fill(float* x, std::size_t n, float value) {
  for (std::size_t i = 0; i < n; ++i) x[i] = value;
}

void normals(const std::uint64_t* bits, std::size_t len, float* cosines, float* sines, std::size_t sine_count) {
  Floats a, b, radius, angle, out;
  fill(a.v + len, kBlock - len, 1.0f);  // a block's unused lanes: log(1) = 0, finite
  fill(b.v + len, kBlock - len, 0.0f);
  for (std::size_t j = 0; j < len; ++j) {
    a.v[j] = static_cast<float>((bits[j] >> 40) + 1) * 0x1.0p-24f;
    b.v[j] = static_cast<float>((bits[j] >> 16) & 0xFFFFFFu) * 0x1.0p-24f;
  }
  radius.view() = -2.0f * a.view().log();
  // the correctly rounded square root (sqrtps, vectorised by the compiler), never Eigen's
  // fast one, which starts from the CPU's approximate reciprocal square root, whose bits
  // differ between CPU makers
  for (float& r : radius.v) r = __builtin_sqrtf(r);
  angle.view() = 6.2831853071795864f * b.view();
  out.view() = radius.view() * angle.view().cos();
  __builtin_memcpy(cosines, out.v, len * sizeof(float));
  if (sine_count) {
    out.view() = radius.view() * angle.view().sin();
    __builtin_memcpy(sines, out.v, sine_count * sizeof(float));
  }
}

void sample_group(const float* mean, const float* stddev, std::size_t dim, const float* noise, std::size_t n,
                  float* tile, float* raw, float* cand) {
  // the Gaussian's parameters repeated along a block, read from the phase a block starts at
  const std::size_t width = kBlock + dim;
  float* mean_tile = tile;
  float* std_tile = tile + width;
  for (std::size_t t = 0; t < width; ++t) {
    mean_tile[t] = mean[t % dim];
    std_tile[t] = stddev[t % dim];
  }
  Floats in, out;
  for (std::size_t i = 0; i < n; i += kBlock) {
    const std::size_t len = n - i < kBlock ? n - i : kBlock;
    const float* __restrict m = mean_tile + i % dim;
    const float* __restrict sd = std_tile + i % dim;
    const float* __restrict z = noise + i;
    float* __restrict x = in.v;
    for (std::size_t j = 0; j < len; ++j) x[j] = m[j] + sd[j] * z[j];
    fill(x + len, kBlock - len, 0.0f);
    __builtin_memcpy(raw + i, x, len * sizeof(float));
    out.view() = in.view().tanh();
    __builtin_memcpy(cand + i, out.v, len * sizeof(float));
  }
}

}  // namespace
}  // namespace xplore::nn::detail::CEM_BLOCKS_NAMESPACE

#undef CEM_BLOCKS_NAMESPACE
#undef CEM_BLOCKS_ALIGNMENT
