// SPDX-License-Identifier: MIT
// CEM: finds the top of concave quadratics, gets better with iterations, is deterministic
// for a seed, and answers with the best candidate it scored; its elites are a stable sort's.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <vector>

#include "../sdk/src/nn/cem_blocks.h"
#include "../sdk/src/nn/elites.h"
#include "xplore/nn/cem.h"
#include "xplore/nn/isa.h"
#include "xplore/rng.h"

namespace xplore::nn {
namespace {

constexpr int kDim = 4;

// one target per group inside (-1, 1)^4
std::vector<float> make_targets(int groups, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<float> t(static_cast<std::size_t>(groups) * kDim);
  for (float& v : t) v = rng.uniform(-0.8f, 0.8f);
  return t;
}

// score = -sum_d w_d (a_d - t_d)^2, a concave quadratic per group
CemScoreFn quadratic(const std::vector<float>& targets, int samples) {
  return [&targets, samples](const float* cand, int rows, float* scores) {
    for (int r = 0; r < rows; ++r) {
      const float* t = targets.data() + (r / samples) * kDim;
      float s = 0.0f;
      for (int d = 0; d < kDim; ++d) {
        const float diff = cand[r * kDim + d] - t[d];
        s -= (1.0f + d) * diff * diff;
      }
      scores[r] = s;
    }
  };
}

double mean_distance(const std::vector<float>& a, const std::vector<float>& b, int groups) {
  double total = 0.0;
  for (int g = 0; g < groups; ++g) {
    double sq = 0.0;
    for (int d = 0; d < kDim; ++d) {
      const double diff = a[g * kDim + d] - b[g * kDim + d];
      sq += diff * diff;
    }
    total += std::sqrt(sq);
  }
  return total / groups;
}

TEST(Cem, FindsTheMaximumOfAConcaveQuadratic) {
  constexpr int kGroups = 8;
  const CemConfig config{64, 6, 6, 1.0f};
  Cem cem(kDim, config);
  const std::vector<float> targets = make_targets(kGroups, 11);
  std::vector<float> out(kGroups * kDim);
  Rng rng(1);
  cem.maximize(kGroups, rng, quadratic(targets, config.samples), out.data());
  for (int g = 0; g < kGroups; ++g)
    for (int d = 0; d < kDim; ++d)
      EXPECT_NEAR(out[g * kDim + d], targets[g * kDim + d], 0.05) << "group " << g << " dim " << d;
}

TEST(Cem, ImprovesWithIterations) {
  constexpr int kGroups = 64;
  const std::vector<float> targets = make_targets(kGroups, 5);
  std::vector<double> distance;
  for (int iterations : {1, 2, 4, 8}) {
    const CemConfig config{64, 6, iterations, 1.0f};
    Cem cem(kDim, config);
    std::vector<float> out(kGroups * kDim);
    Rng rng(2);
    cem.maximize(kGroups, rng, quadratic(targets, config.samples), out.data());
    distance.push_back(mean_distance(out, targets, kGroups));
  }
  for (std::size_t i = 1; i < distance.size(); ++i)
    EXPECT_LT(distance[i], distance[i - 1]) << "iterations step " << i;
  EXPECT_LT(distance.back(), 0.25 * distance.front());
}

TEST(Cem, DeterministicForASeed) {
  constexpr int kGroups = 5;
  const CemConfig config{32, 4, 3, 1.0f};
  const std::vector<float> targets = make_targets(kGroups, 9);
  auto solve = [&](std::uint64_t seed) {
    Cem cem(kDim, config);
    std::vector<float> out(kGroups * kDim);
    Rng rng(seed);
    cem.maximize(kGroups, rng, quadratic(targets, config.samples), out.data());
    return out;
  };
  EXPECT_EQ(solve(4), solve(4));
  EXPECT_NE(solve(4), solve(5));

  // reusing one solver gives the same answers as a fresh one
  Cem cem(kDim, config);
  std::vector<float> out(kGroups * kDim);
  Rng rng(4);
  cem.maximize(2, rng, quadratic(targets, config.samples), out.data());
  rng = Rng(4);
  cem.maximize(kGroups, rng, quadratic(targets, config.samples), out.data());
  EXPECT_EQ(out, solve(4));
}

// groups are shared among threads in parts of 16: 37 groups make three parts, the last
// one short, and every answer and the generator's state after the call are the same bits
TEST(Cem, SameAnswersAtAnyThreadCount) {
  constexpr int kGroups = 37;
  const CemConfig config{64, 6, 3, 1.0f};
  const std::vector<float> targets = make_targets(kGroups, 11);
  auto solve = [&](int threads) {
    Cem cem(kDim, config);
    cem.set_threads(threads);
    std::vector<float> out(kGroups * kDim);
    Rng rng(6);
    cem.maximize(kGroups, rng, quadratic(targets, config.samples), out.data());
    out.push_back(rng.uniform(0.0f, 1.0f));
    return out;
  };
  const std::vector<float> one = solve(1);
  EXPECT_EQ(solve(2), one);
  EXPECT_EQ(solve(3), one);
  EXPECT_THROW(Cem(kDim, config).set_threads(0), std::invalid_argument);
}

TEST(Cem, ScoresOncePerIterationAndAnswersWithTheBestSeen) {
  constexpr int kGroups = 3;
  const CemConfig config{16, 3, 4, 1.0f};
  const std::vector<float> targets = make_targets(kGroups, 2);
  const CemScoreFn inner = quadratic(targets, config.samples);

  // later iterations are handicapped, so the answer must be remembered from the first;
  // the score function records the best candidate it has seen per group
  for (float handicap : {0.0f, 10.0f}) {
    SCOPED_TRACE("handicap " + std::to_string(handicap));
    int calls = 0;
    bool in_range = true;
    std::vector<float> best(kGroups, -std::numeric_limits<float>::infinity());
    std::vector<float> best_action(kGroups * kDim);
    CemScoreFn score = [&](const float* cand, int rows, float* scores) {
      EXPECT_EQ(rows, kGroups * config.samples);
      inner(cand, rows, scores);
      for (int r = 0; r < rows; ++r) {
        scores[r] -= handicap * static_cast<float>(calls);
        const int g = r / config.samples;
        if (scores[r] > best[g]) {
          best[g] = scores[r];
          std::copy_n(cand + r * kDim, kDim, best_action.data() + g * kDim);
        }
        for (int d = 0; d < kDim; ++d) in_range = in_range && std::abs(cand[r * kDim + d]) <= 1.0f;
      }
      ++calls;
    };
    Cem cem(kDim, config);
    std::vector<float> out(kGroups * kDim);
    Rng rng(8);
    cem.maximize(kGroups, rng, score, out.data());
    EXPECT_EQ(calls, config.iterations);
    EXPECT_TRUE(in_range);
    EXPECT_EQ(out, best_action);
  }
}

TEST(Cem, NanScoresNeverWin) {
  const CemConfig config{8, 2, 2, 1.0f};
  Cem cem(1, config);
  float out = 0.0f;
  Rng rng(1);
  // every even row scores NaN, odd rows score their action
  cem.maximize(
      1, rng,
      [](const float* cand, int rows, float* scores) {
        for (int r = 0; r < rows; ++r)
          scores[r] = (r % 2 == 0) ? std::numeric_limits<float>::quiet_NaN() : cand[r];
      },
      &out);
  EXPECT_FALSE(std::isnan(out));
  EXPECT_GT(out, -1.0f);
}

// The elites of every group are the first k of a stable sort by descending score, on the
// path of the instruction set in use (eight groups side by side with AVX2, one at a time on
// the baseline: this test runs on both) and for group counts and k on either side of its
// limits: scores of few distinct values (ties everywhere), -inf among them, and signed zeros
TEST(Elites, AreAStableSortsFirstKWithTiesInfinitiesAndSignedZeros) {
  Rng rng(5);
  const float values[] = {-std::numeric_limits<float>::infinity(), -1.0f, -0.0f, 0.0f, 0.5f, 2.0f,
                          std::numeric_limits<float>::infinity()};
  std::size_t checked = 0;
  for (const std::size_t samples : {1u, 4u, 7u, 32u, 33u}) {
    for (std::size_t k = 1; k <= std::min<std::size_t>(samples, 10); ++k) {
      for (const std::size_t groups : {1u, 7u, 8u, 9u, 17u}) {
        std::vector<float> scores(groups * samples);
        for (float& v : scores) {
          const auto pick = static_cast<std::size_t>(rng.uniform(0.0f, 7.0f));
          v = (checked % 2 == 0) ? values[std::min<std::size_t>(pick, 6)] : rng.uniform(-1.0f, 1.0f);
        }
        std::vector<int> order(groups * k, -1);
        detail::elites_of_groups(scores.data(), groups, samples, k, order.data());
        for (std::size_t g = 0; g < groups; ++g) {
          const float* s = scores.data() + g * samples;
          std::vector<int> expected(samples);
          std::iota(expected.begin(), expected.end(), 0);
          std::stable_sort(expected.begin(), expected.end(), [s](int a, int b) { return s[a] > s[b]; });
          for (std::size_t e = 0; e < k; ++e)
            ASSERT_EQ(order[g * k + e], expected[e]) << "samples " << samples << ", k " << k << ", groups " << groups
                                                     << ", group " << g << ", elite " << e << " on "
                                                     << isa_name(active_isa());
        }
        ++checked;
      }
    }
  }
  EXPECT_EQ(checked, 5u * (1 + 4 + 7 + 10 + 10));
}

// The AVX compilation of CEM's sampling gives the baseline one's bits on every value: the
// normals of 1.3M random draws and of the extreme ones, and the samples and their tanh over
// every kind of float (tiny, huge, signed zeros, infinities, NaN), for several dimensions and
// group sizes that end inside a block.
TEST(CemBlocks, AvxGivesTheBaselineBits) {
  if (best_supported_isa() == Isa::baseline) GTEST_SKIP() << "this CPU has no AVX2";
  const detail::CemBlocks& base = detail::cem_blocks(Isa::baseline);
  const detail::CemBlocks& avx = detail::cem_blocks(Isa::avx2);
  auto same_bits = [](const std::vector<float>& a, const std::vector<float>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
  };

  Rng rng(31);
  std::vector<std::uint64_t> bits(64);
  std::vector<float> cos_a(64), sin_a(64), cos_b(64), sin_b(64);
  for (int block = 0; block < 20000; ++block) {
    for (auto& b : bits) b = rng.next_u64();
    if (block == 0) std::fill(bits.begin(), bits.end(), 0);  // u1 = 2^-24, u2 = 0
    if (block == 1) std::fill(bits.begin(), bits.end(), ~std::uint64_t{0});  // u1 = 1: radius 0
    const std::size_t len = block > 1 && block % 7 == 0 ? 1 + static_cast<std::size_t>(block) % 64 : 64;
    const std::size_t sines = block % 5 == 0 ? len - 1 : len;
    std::fill(cos_a.begin(), cos_a.end(), 0.0f);
    std::fill(sin_a.begin(), sin_a.end(), 0.0f);
    cos_b = cos_a;
    sin_b = sin_a;
    base.normals(bits.data(), len, cos_a.data(), sin_a.data(), sines);
    avx.normals(bits.data(), len, cos_b.data(), sin_b.data(), sines);
    ASSERT_TRUE(same_bits(cos_a, cos_b) && same_bits(sin_a, sin_b)) << "block " << block;
  }

  const float specials[] = {0.0f, -0.0f, 1e-45f, -1e-40f, 1e-20f, 0.5f, -0.5f, 4.97f, -9.1f, 9.1f, 1e30f,
                            -1e30f, std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity(),
                            std::numeric_limits<float>::quiet_NaN()};
  for (const std::size_t dim : {1u, 3u, 6u, 17u}) {
    for (const std::size_t samples : {1u, 32u, 64u, 100u}) {
      const std::size_t n = dim * samples;
      std::vector<float> mean(dim), stddev(dim), noise(n), tile(2 * (64 + dim));
      for (int trial = 0; trial < 200; ++trial) {
        for (auto& m : mean) m = rng.uniform(-3.0f, 3.0f);
        for (auto& d : stddev) d = rng.uniform(0.0f, 2.0f);
        for (std::size_t v = 0; v < n; ++v)
          noise[v] = trial % 4 == 0 ? specials[(v + static_cast<std::size_t>(trial)) % std::size(specials)]
                                    : rng.uniform(-6.0f, 6.0f);
        if (trial % 4 == 0) {  // the special values themselves
          std::fill(stddev.begin(), stddev.end(), 1.0f);
          std::fill(mean.begin(), mean.end(), 0.0f);
        }
        std::vector<float> raw_a(n), cand_a(n), raw_b(n), cand_b(n);
        base.sample_group(mean.data(), stddev.data(), dim, noise.data(), n, tile.data(), raw_a.data(), cand_a.data());
        avx.sample_group(mean.data(), stddev.data(), dim, noise.data(), n, tile.data(), raw_b.data(), cand_b.data());
        ASSERT_TRUE(same_bits(raw_a, raw_b) && same_bits(cand_a, cand_b))
            << "dim " << dim << ", samples " << samples << ", trial " << trial;
      }
    }
  }
}

TEST(Cem, RejectsBadConfigs) {
  EXPECT_THROW(Cem(0, CemConfig{}), std::invalid_argument);
  EXPECT_THROW(Cem(2, CemConfig{4, 5, 1, 1.0f}), std::invalid_argument);
  EXPECT_THROW(Cem(2, CemConfig{4, 0, 1, 1.0f}), std::invalid_argument);
  EXPECT_THROW(Cem(2, CemConfig{4, 2, 0, 1.0f}), std::invalid_argument);
}

}  // namespace
}  // namespace xplore::nn
