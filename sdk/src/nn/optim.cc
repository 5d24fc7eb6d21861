// SPDX-License-Identifier: MIT
// Adam and RMSProp over flat parameter spans, following PyTorch's update rules.
#include "xplore/nn/optim.h"

#include "parallel.h"
#include "xplore/nn/isa.h"

#include "blocks.h"

#include <algorithm>
#if defined(__x86_64__)
#include <immintrin.h>
// GCC 12: the same false positive inside its AVX-512 intrinsics, raised where they are inlined
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

namespace xplore::nn {
namespace {

// The updates run on aligned fixed-size blocks (blocks.h), or on AVX-512 and AVX2 vectors
// with the same operations in the same order: the same bits on every instruction set.
using detail::Block;
using detail::kBlock;

void load_block(Block& b, const float* src, std::size_t len) {
  std::memcpy(b.data(), src, len * sizeof(float));
  std::fill(b.data() + len, b.data() + kBlock, 0.0f);
}

void store_block(const Block& b, float* dst, std::size_t len) {
  std::memcpy(dst, b.data(), len * sizeof(float));
}

void check_sizes(const char* who, std::size_t state, std::size_t params, std::size_t grads) {
  if (params != state || grads != state)
    throw std::invalid_argument(std::string(who) + ": expected " + std::to_string(state) +
                                " parameters and gradients, got " + std::to_string(params) +
                                " and " + std::to_string(grads));
}

#if defined(__x86_64__)
// A last vector of fewer than 8 floats goes through zero-padded copies (AVX2's masked
// stores are slow): copies[b] gets the `live` floats at from[b], zeros after them
template <std::size_t N>
void stage_tail(float (&copies)[N][8], const float* const (&from)[N], std::size_t live) {
  for (std::size_t b = 0; b < N; ++b) {
    std::fill(copies[b], copies[b] + 8, 0.0f);
    std::copy(from[b], from[b] + live, copies[b]);
  }
}

// One Adam step's constants and buffers
struct AdamStep {
  float b1, b2, step_size, sqrt_correction2, eps;
  float* params;
  const float* grads;
  float* m;
  float* v;
};

// Parameters [begin, end) of one step, 16 at a time, the tail under a mask: every element
// takes the same instructions, and the same operations in the same order as the blocks of
// Eigen below (no FMA), so both give the same bits. Compiled for AVX-512 by its target
// attribute, called only where the SDK's kernels run on AVX-512 (xplore/nn/isa.h).
[[gnu::target("avx512f")]] void adam_range_avx512(const AdamStep& job, std::size_t begin, std::size_t end) {
  const __m512 vb1 = _mm512_set1_ps(job.b1), vb2 = _mm512_set1_ps(job.b2), va1 = _mm512_set1_ps(1.0f - job.b1),
               va2 = _mm512_set1_ps(1.0f - job.b2), vstep = _mm512_set1_ps(job.step_size),
               vc2 = _mm512_set1_ps(job.sqrt_correction2), veps = _mm512_set1_ps(job.eps);
  float* __restrict params = job.params;
  const float* __restrict grads = job.grads;
  float* __restrict ms = job.m;
  float* __restrict vs = job.v;
  for (std::size_t i = begin; i < end; i += 16) {
    const __mmask16 k = end - i >= 16 ? __mmask16(0xffff) : __mmask16((1u << (end - i)) - 1u);
    const __m512 g = _mm512_maskz_loadu_ps(k, grads + i);
    const __m512 m = _mm512_add_ps(_mm512_mul_ps(vb1, _mm512_maskz_loadu_ps(k, ms + i)), _mm512_mul_ps(va1, g));
    const __m512 v =
        _mm512_add_ps(_mm512_mul_ps(vb2, _mm512_maskz_loadu_ps(k, vs + i)), _mm512_mul_ps(va2, _mm512_mul_ps(g, g)));
    const __m512 denom = _mm512_add_ps(_mm512_div_ps(_mm512_sqrt_ps(v), vc2), veps);
    const __m512 p =
        _mm512_sub_ps(_mm512_maskz_loadu_ps(k, params + i), _mm512_div_ps(_mm512_mul_ps(vstep, m), denom));
    _mm512_mask_storeu_ps(ms + i, k, m);
    _mm512_mask_storeu_ps(vs + i, k, v);
    _mm512_mask_storeu_ps(params + i, k, p);
  }
}

// The same, 8 at a time (no FMA: the multiplies and adds of the other two); a tail of
// fewer than 8 goes through a zero-padded copy, as AVX2's masked stores are slow
[[gnu::target("avx2,fma")]] void adam_range_avx2(const AdamStep& job, std::size_t begin, std::size_t end) {
  const __m256 vb1 = _mm256_set1_ps(job.b1), vb2 = _mm256_set1_ps(job.b2), va1 = _mm256_set1_ps(1.0f - job.b1),
               va2 = _mm256_set1_ps(1.0f - job.b2), vstep = _mm256_set1_ps(job.step_size),
               vc2 = _mm256_set1_ps(job.sqrt_correction2), veps = _mm256_set1_ps(job.eps);
  float* __restrict params = job.params;
  const float* __restrict grads = job.grads;
  float* __restrict ms = job.m;
  float* __restrict vs = job.v;
  alignas(32) float tail[4][8];
  for (std::size_t i = begin; i < end; i += 8) {
    const std::size_t live = std::min<std::size_t>(8, end - i);
    float *pp = params + i, *mp = ms + i, *vp = vs + i;
    const float* gp = grads + i;
    if (live < 8) {
      stage_tail(tail, {pp, gp, mp, vp}, live);
      pp = tail[0], gp = tail[1], mp = tail[2], vp = tail[3];
    }
    const __m256 g = _mm256_loadu_ps(gp);
    const __m256 m = _mm256_add_ps(_mm256_mul_ps(vb1, _mm256_loadu_ps(mp)), _mm256_mul_ps(va1, g));
    const __m256 v = _mm256_add_ps(_mm256_mul_ps(vb2, _mm256_loadu_ps(vp)), _mm256_mul_ps(va2, _mm256_mul_ps(g, g)));
    const __m256 denom = _mm256_add_ps(_mm256_div_ps(_mm256_sqrt_ps(v), vc2), veps);
    const __m256 p = _mm256_sub_ps(_mm256_loadu_ps(pp), _mm256_div_ps(_mm256_mul_ps(vstep, m), denom));
    _mm256_storeu_ps(mp, m);
    _mm256_storeu_ps(vp, v);
    _mm256_storeu_ps(pp, p);
    if (live < 8) {
      std::copy(tail[0], tail[0] + live, params + i);
      std::copy(tail[2], tail[2] + live, ms + i);
      std::copy(tail[3], tail[3] + live, vs + i);
    }
  }
}

// One RMSProp step's constants and buffers
struct RmsPropStep {
  float alpha, lr, eps, momentum;
  bool centered;
  float* params;
  const float* grads;
  float* sq;
  float* mean;
  float* mom;
};

// One RMSProp step over [0, n), 8 at a time, a tail of fewer through zero-padded copies:
// the operations of RmsProp::step's blocks in their order (no FMA; the max in Eigen's
// argument order, max(0, x), so a NaN goes through as it does there), so both give the
// same bits. Eigen's blocks, compiled for baseline x86-64, 4 floats at a time through
// copies, took 19% of a MinAtar Breakout DDQN run (perf record).
[[gnu::target("avx2")]] void rmsprop_avx2(const RmsPropStep& job, std::size_t n) {
  const __m256 va = _mm256_set1_ps(job.alpha), vb = _mm256_set1_ps(1.0f - job.alpha), vlr = _mm256_set1_ps(job.lr),
               veps = _mm256_set1_ps(job.eps), vmomentum = _mm256_set1_ps(job.momentum), zero = _mm256_setzero_ps();
  alignas(32) float tail[5][8];
  for (std::size_t i = 0; i < n; i += 8) {
    const std::size_t live = std::min<std::size_t>(8, n - i);
    float *pp = job.params + i, *sp = job.sq + i, *mp = job.mean + i, *op = job.mom + i;
    const float* gp = job.grads + i;
    if (live < 8) {
      stage_tail(tail, {pp, gp, sp, mp, op}, live);
      pp = tail[0], gp = tail[1], sp = tail[2], mp = tail[3], op = tail[4];
    }
    const __m256 g = _mm256_loadu_ps(gp);
    const __m256 sq = _mm256_add_ps(_mm256_mul_ps(va, _mm256_loadu_ps(sp)), _mm256_mul_ps(vb, _mm256_mul_ps(g, g)));
    __m256 denom;
    if (job.centered) {
      const __m256 mean = _mm256_add_ps(_mm256_mul_ps(va, _mm256_loadu_ps(mp)), _mm256_mul_ps(vb, g));
      denom = _mm256_add_ps(_mm256_sqrt_ps(_mm256_max_ps(zero, _mm256_sub_ps(sq, _mm256_mul_ps(mean, mean)))), veps);
      _mm256_storeu_ps(mp, mean);
    } else {
      denom = _mm256_add_ps(_mm256_sqrt_ps(sq), veps);
    }
    __m256 p = _mm256_loadu_ps(pp);
    if (job.momentum > 0.0f) {
      const __m256 mom = _mm256_add_ps(_mm256_mul_ps(vmomentum, _mm256_loadu_ps(op)), _mm256_div_ps(g, denom));
      p = _mm256_sub_ps(p, _mm256_mul_ps(vlr, mom));
      _mm256_storeu_ps(op, mom);
    } else {
      p = _mm256_sub_ps(p, _mm256_div_ps(_mm256_mul_ps(vlr, g), denom));
    }
    _mm256_storeu_ps(pp, p);
    _mm256_storeu_ps(sp, sq);
    if (live < 8) {
      std::copy(tail[0], tail[0] + live, job.params + i);
      std::copy(tail[2], tail[2] + live, job.sq + i);
      std::copy(tail[3], tail[3] + live, job.mean + i);
      std::copy(tail[4], tail[4] + live, job.mom + i);
    }
  }
}
#endif

}  // namespace

struct Adam::Impl {
  AdamConfig config_;
  std::vector<float> m_, v_;  // first and second moments
  std::uint64_t t_ = 0;
  int threads_ = 1;
};

Adam::Adam() = default;
XPLORE_PIMPL_MEMBERS_DEFAULT(Adam);

Adam::Adam(std::size_t num_params, AdamConfig config)
    : impl_(std::in_place, Impl{config, std::vector<float>(num_params, 0.0f), std::vector<float>(num_params, 0.0f)}) {}

const AdamConfig& Adam::config() const { return impl_->config_; }
void Adam::set_threads(int threads) { impl_->threads_ = threads < 1 ? 1 : threads; }
std::uint64_t Adam::steps() const { return impl_->t_; }

void Adam::step(std::span<float> params, std::span<const float> grads) {
  Impl& d = *impl_;
  check_sizes("Adam::step", d.m_.size(), params.size(), grads.size());
  ++d.t_;
  // bias corrections in double, as PyTorch computes them on the host
  const double t = static_cast<double>(d.t_);
  const double correction1 = 1.0 - std::pow(static_cast<double>(d.config_.beta1), t);
  const double correction2 = 1.0 - std::pow(static_cast<double>(d.config_.beta2), t);
  const auto step_size = static_cast<float>(d.config_.lr / correction1);
  const auto sqrt_correction2 = static_cast<float>(std::sqrt(correction2));

  const float b1 = d.config_.beta1, b2 = d.config_.beta2, eps = d.config_.eps;
#if defined(__x86_64__)
  if (active_isa() != Isa::baseline) {
    // parts of 4096 parameters (a multiple of 16), shared among the threads; each part runs
    // in a function of its own over restrict pointers and values, so the loop keeps its
    // constants in registers (a closure over references reloaded them all every 16 values,
    // which made the step 2.5x slower)
    const AdamStep job{b1, b2, step_size, sqrt_correction2, eps, params.data(), grads.data(), d.m_.data(), d.v_.data()};
    const std::size_t n = d.m_.size();
    constexpr std::size_t kPart = 4096;
    auto part = [&](int index, int) {
      const std::size_t begin = static_cast<std::size_t>(index) * kPart;
      if (active_isa() == Isa::avx512) adam_range_avx512(job, begin, std::min(n, begin + kPart));
      else adam_range_avx2(job, begin, std::min(n, begin + kPart));
    };
    detail::parallel_for(n >= 4 * kPart ? d.threads_ : 1, static_cast<int>((n + kPart - 1) / kPart), part);
    return;
  }
#endif
  Block p, g, m, v;
  for (std::size_t i = 0; i < d.m_.size(); i += kBlock) {
    const std::size_t len = std::min(kBlock, d.m_.size() - i);
    load_block(p, params.data() + i, len);
    load_block(g, grads.data() + i, len);
    load_block(m, d.m_.data() + i, len);
    load_block(v, d.v_.data() + i, len);
    m = b1 * m + (1.0f - b1) * g;
    v = b2 * v + (1.0f - b2) * g.square();
    p -= step_size * m / (detail::sqrt_exact(v) / sqrt_correction2 + eps);
    store_block(p, params.data() + i, len);
    store_block(m, d.m_.data() + i, len);
    store_block(v, d.v_.data() + i, len);
  }
}

void Adam::save(ArchiveWriter& out, std::string_view name) const {
  const Impl& d = *impl_;
  ArchiveWriter w = out.scope(name);
  w.put_floats("m", d.m_);
  w.put_floats("v", d.v_);
  w.put_u64("step", d.t_);
}

void Adam::load(const ArchiveReader& in, std::string_view name) {
  Impl& d = *impl_;
  const ArchiveReader r = in.scope(name);
  r.get_floats("m", d.m_);
  r.get_floats("v", d.v_);
  d.t_ = r.get_u64("step");
}

struct RmsProp::Impl {
  RmsPropConfig config_;
  std::vector<float> sq_, mean_, mom_;  // squared-gradient and gradient averages, momentum
};

RmsProp::RmsProp() = default;
XPLORE_PIMPL_MEMBERS_DEFAULT(RmsProp);

RmsProp::RmsProp(std::size_t num_params, RmsPropConfig config)
    : impl_(std::in_place, Impl{config, std::vector<float>(num_params, 0.0f), std::vector<float>(num_params, 0.0f),
                                std::vector<float>(num_params, 0.0f)}) {}

const RmsPropConfig& RmsProp::config() const { return impl_->config_; }

void RmsProp::step(std::span<float> params, std::span<const float> grads) {
  Impl& d = *impl_;
  check_sizes("RmsProp::step", d.sq_.size(), params.size(), grads.size());
  const float alpha = d.config_.decay, lr = d.config_.lr, eps = d.config_.eps;
  const float momentum = d.config_.momentum;
#if defined(__x86_64__)
  if (active_isa() != Isa::baseline) {
    rmsprop_avx2(RmsPropStep{alpha, lr, eps, momentum, d.config_.centered, params.data(), grads.data(), d.sq_.data(),
                             d.mean_.data(), d.mom_.data()},
                 d.sq_.size());
    return;
  }
#endif
  Block p, g, sq, mean, mom, denom;
  for (std::size_t i = 0; i < d.sq_.size(); i += kBlock) {
    const std::size_t len = std::min(kBlock, d.sq_.size() - i);
    load_block(p, params.data() + i, len);
    load_block(g, grads.data() + i, len);
    load_block(sq, d.sq_.data() + i, len);

    // square_avg = alpha sq + (1 - alpha) g^2; eps goes outside the square root
    sq = alpha * sq + (1.0f - alpha) * g.square();
    if (d.config_.centered) {
      // centred: sqrt(E[g^2] - E[g]^2); the max(0) only guards rounding below zero
      load_block(mean, d.mean_.data() + i, len);
      mean = alpha * mean + (1.0f - alpha) * g;
      denom = detail::sqrt_exact((sq - mean.square()).max(0.0f)) + eps;
      store_block(mean, d.mean_.data() + i, len);
    } else {
      denom = detail::sqrt_exact(sq) + eps;
    }
    if (momentum > 0.0f) {
      load_block(mom, d.mom_.data() + i, len);
      mom = momentum * mom + g / denom;
      p -= lr * mom;
      store_block(mom, d.mom_.data() + i, len);
    } else {
      p -= lr * g / denom;
    }
    store_block(p, params.data() + i, len);
    store_block(sq, d.sq_.data() + i, len);
  }
}

void RmsProp::save(ArchiveWriter& out, std::string_view name) const {
  const Impl& d = *impl_;
  ArchiveWriter w = out.scope(name);
  w.put_floats("square_avg", d.sq_);
  w.put_floats("grad_avg", d.mean_);
  w.put_floats("momentum", d.mom_);
}

void RmsProp::load(const ArchiveReader& in, std::string_view name) {
  Impl& d = *impl_;
  const ArchiveReader r = in.scope(name);
  r.get_floats("square_avg", d.sq_);
  r.get_floats("grad_avg", d.mean_);
  r.get_floats("momentum", d.mom_);
}

}  // namespace xplore::nn
