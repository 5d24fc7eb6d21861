// SPDX-License-Identifier: MIT
// CEM's element-wise sampling (internal to libxplore_sdk): the Box-Muller normals and the
// squashed samples, in two compilations of one source (cem_blocks.inc), picked by the
// instruction set in use: Eigen's SSE2 packets for baseline x86-64 (cem_blocks.cc), and
// its 256-bit AVX packets, without FMA, on CPUs with AVX2 (cem_blocks_avx.cc). Eigen's
// log, sine, cosine and tanh are one algorithm for every packet width, made of multiplies
// and adds in one order, so both give the same bits (tests/unit/nn_cem_test.cc checks it
// on millions of values); the wider one takes about 0.6 of the time (perf record of CEM
// acting: normals 3.1% -> 1.8%, samples 1.5% -> 1.0% of its samples).
#pragma once

#include "xplore/nn/isa.h"

#include <cstddef>
#include <cstdint>

namespace xplore::nn::detail {

struct CemBlocks {
  // Box-Muller on up to 64 draws: draw j's 64 bits give two 24-bit uniforms, u1 in (0, 1]
  // and u2 in [0, 1), and the pair a cosine normal, to cosines[j] (j < len), and a sine
  // normal, to sines[j] (j < sine_count <= len)
  void (*normals)(const std::uint64_t* bits, std::size_t len, float* cosines, float* sines, std::size_t sine_count);
  // One group's n = samples x dim values: raw = mean + stddev * noise (value v has
  // dimension v % dim), then cand = tanh(raw). `tile` has room for 2 (64 + dim) floats.
  void (*sample_group)(const float* mean, const float* stddev, std::size_t dim, const float* noise, std::size_t n,
                       float* tile, float* raw, float* cand);
};

extern const CemBlocks kBaselineCemBlocks;  // cem_blocks.cc
extern const CemBlocks kAvxCemBlocks;       // cem_blocks_avx.cc: only where the CPU has AVX2

// The blocks of an instruction set (the CPU must support it), and those of the one in use.
const CemBlocks& cem_blocks(Isa isa);
const CemBlocks& active_cem_blocks();

}  // namespace xplore::nn::detail
