// The cross-entropy method over tanh-squashed Gaussians, many problems per call.
#include "xplore/nn/cem.h"

// GCC 12 warns about _mm512_undefined_ps inside its own AVX-512 headers (a false positive),
// and Eigen 3.4 has unused variables when it is not included as a system header
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wunused-variable"
#include <Eigen/Core>
#pragma GCC diagnostic pop

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

namespace xplore::nn {
namespace {

template <typename T>
void grow(std::vector<T>& v, std::size_t n) {
  if (v.size() < n) v.resize(n);
}

// Eigen's transcendental functions run on aligned fixed-size blocks only, so every element
// takes the packet path: over an unaligned buffer Eigen would peel a head and tail into
// scalar code with different rounding, and results would depend on buffer addresses.
constexpr std::size_t kBlock = 64;
using Block = Eigen::Array<float, kBlock, 1>;

// fills z[0, n) with standard normals: one 64-bit draw gives two 24-bit uniforms, and
// Box-Muller turns each pair into a cosine and a sine normal; `scratch` holds 2 ceil(n/2)
void fill_normals(Rng& rng, float* z, std::size_t n, std::vector<float>& scratch) {
  if (n == 0) return;
  const std::size_t pairs = (n + 1) / 2;
  grow(scratch, 2 * pairs);
  float* u1 = scratch.data();
  float* u2 = scratch.data() + pairs;
  for (std::size_t i = 0; i < pairs; ++i) {
    const std::uint64_t bits = rng.next_u64();
    u1[i] = static_cast<float>((bits >> 40) + 1) * 0x1.0p-24f;          // (0, 1]
    u2[i] = static_cast<float>((bits >> 16) & 0xFFFFFFu) * 0x1.0p-24f;  // [0, 1)
  }
  // cosines go to z[0, pairs), sines to z[pairs, n)
  Block a, b, radius, angle, out;
  for (std::size_t i = 0; i < pairs; i += kBlock) {
    const std::size_t len = std::min(kBlock, pairs - i);
    a.setOnes();
    b.setZero();
    std::memcpy(a.data(), u1 + i, len * sizeof(float));
    std::memcpy(b.data(), u2 + i, len * sizeof(float));
    radius = (-2.0f * a.log()).sqrt();
    angle = 6.2831853071795864f * b;
    out = radius * angle.cos();
    std::memcpy(z + i, out.data(), len * sizeof(float));
    const std::size_t sines = std::min(len, n - pairs - std::min(n - pairs, i));
    if (sines) {
      out = radius * angle.sin();
      std::memcpy(z + pairs + i, out.data(), sines * sizeof(float));
    }
  }
}

// x[0, n) = tanh(x)
void tanh_in_place(float* x, std::size_t n) {
  Block in, out;
  for (std::size_t i = 0; i < n; i += kBlock) {
    const std::size_t len = std::min(kBlock, n - i);
    in.setZero();
    std::memcpy(in.data(), x + i, len * sizeof(float));
    out = in.tanh();
    std::memcpy(x + i, out.data(), len * sizeof(float));
  }
}

}  // namespace

Cem::Cem(int action_dim, CemConfig config) : action_dim_(action_dim), config_(config) {
  if (action_dim <= 0)
    throw std::invalid_argument("Cem: action_dim must be positive, got " +
                                std::to_string(action_dim));
  if (config.samples <= 0 || config.elites <= 0 || config.elites > config.samples)
    throw std::invalid_argument("Cem: expected 1 <= elites <= samples, got elites " +
                                std::to_string(config.elites) + " and samples " +
                                std::to_string(config.samples));
  if (config.iterations <= 0)
    throw std::invalid_argument("Cem: iterations must be positive, got " +
                                std::to_string(config.iterations));
  if (!(config.init_std > 0.0f) || !(config.min_std >= 0.0f))
    throw std::invalid_argument("Cem: init_std must be positive and min_std non-negative");
}

void Cem::maximize(int groups, Rng& rng, const CemScoreFn& score, float* out) {
  if (groups < 0) throw std::invalid_argument("Cem::maximize: negative group count");
  if (groups == 0) return;
  const std::size_t dim = static_cast<std::size_t>(action_dim_);
  const std::size_t samples = static_cast<std::size_t>(config_.samples);
  const std::size_t elites = static_cast<std::size_t>(config_.elites);
  const std::size_t rows = static_cast<std::size_t>(groups) * samples;
  const std::size_t values = rows * dim;

  grow(mean_, groups * dim);
  grow(std_, groups * dim);
  grow(raw_, values);
  grow(cand_, values);
  grow(scores_, rows);
  grow(best_score_, static_cast<std::size_t>(groups));
  grow(order_, samples);
  std::fill_n(mean_.begin(), groups * dim, 0.0f);
  std::fill_n(std_.begin(), groups * dim, config_.init_std);

  for (int it = 0; it < config_.iterations; ++it) {
    // sample pre-squash values around each group's Gaussian, squash into [-1, 1]
    fill_normals(rng, raw_.data(), values, noise_);
    for (std::size_t g = 0; g < static_cast<std::size_t>(groups); ++g) {
      const float* mean = mean_.data() + g * dim;
      const float* stddev = std_.data() + g * dim;
      for (std::size_t s = 0; s < samples; ++s) {
        float* x = raw_.data() + (g * samples + s) * dim;
        for (std::size_t d = 0; d < dim; ++d) x[d] = mean[d] + stddev[d] * x[d];
      }
    }
    std::memcpy(cand_.data(), raw_.data(), values * sizeof(float));
    tanh_in_place(cand_.data(), values);

    // one scoring call for every group's candidates
    score(cand_.data(), static_cast<int>(rows), scores_.data());
    for (std::size_t i = 0; i < rows; ++i)
      if (std::isnan(scores_[i])) scores_[i] = -std::numeric_limits<float>::infinity();

    for (std::size_t g = 0; g < static_cast<std::size_t>(groups); ++g) {
      // elites: the best `elites` samples of this group, ties to the lower index
      const float* s = scores_.data() + g * samples;
      std::iota(order_.begin(), order_.begin() + samples, 0);
      std::partial_sort(order_.begin(), order_.begin() + elites, order_.begin() + samples,
                        [s](int a, int b) { return s[a] > s[b] || (s[a] == s[b] && a < b); });

      // the best candidate over all iterations is the answer
      const int top = order_[0];
      if (it == 0 || s[top] > best_score_[g]) {
        best_score_[g] = s[top];
        std::memcpy(out + g * dim, cand_.data() + (g * samples + top) * dim, dim * sizeof(float));
      }

      // refit the Gaussian to the elites' pre-squash values (not needed after the last)
      if (it + 1 == config_.iterations) continue;
      float* mean = mean_.data() + g * dim;
      float* stddev = std_.data() + g * dim;
      for (std::size_t d = 0; d < dim; ++d) {
        float sum = 0.0f;
        for (std::size_t e = 0; e < elites; ++e) sum += raw_[(g * samples + order_[e]) * dim + d];
        const float m = sum / static_cast<float>(elites);
        float sq = 0.0f;
        for (std::size_t e = 0; e < elites; ++e) {
          const float diff = raw_[(g * samples + order_[e]) * dim + d] - m;
          sq += diff * diff;
        }
        mean[d] = m;
        stddev[d] = std::max(std::sqrt(sq / static_cast<float>(elites)), config_.min_std);
      }
    }
  }
}

}  // namespace xplore::nn
