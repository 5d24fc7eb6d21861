// SPDX-License-Identifier: MIT
// Adam and RMSProp: the first two steps against values worked out by hand (in double,
// PyTorch's formulas), both bit for bit the scalar formula on every path, and
// checkpoints that continue exactly.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "xplore/archive.h"
#include "xplore/nn/isa.h"
#include "xplore/nn/optim.h"

namespace xplore::nn {
namespace {

const std::vector<float> kStart = {1.0f, -2.0f, 0.5f};
const std::vector<float> kGrad1 = {0.5f, -1.0f, 0.0f};
const std::vector<float> kGrad2 = {0.1f, 0.2f, -0.3f};

void expect_near_all(const std::vector<float>& got, const std::vector<double>& want, double tol) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) EXPECT_NEAR(got[i], want[i], tol) << "index " << i;
}

TEST(Adam, MatchesHandComputedFirstTwoSteps) {
  // lr 0.1, betas (0.9, 0.999), eps 1e-8: step 1 moves each non-zero-gradient parameter by
  // exactly lr against its gradient's sign; step 2 by lr mhat / (sqrt(vhat) + eps)
  Adam adam(3, AdamConfig{0.1f, 0.9f, 0.999f, 1e-8f});
  std::vector<float> p = kStart;
  adam.step(p, kGrad1);
  expect_near_all(p, {0.9, -1.9, 0.5}, 1e-6);
  EXPECT_EQ(adam.steps(), 1u);
  adam.step(p, kGrad2);
  expect_near_all(p, {0.819695906, -1.84889739, 0.574413679}, 2e-6);
  EXPECT_EQ(adam.steps(), 2u);
}

TEST(RmsProp, PlainMatchesHandComputedFirstTwoSteps) {
  RmsProp rms(3, RmsPropConfig{0.01f, 0.9f, 1e-5f, 0.0f, false});
  std::vector<float> p = kStart;
  rms.step(p, kGrad1);
  expect_near_all(p, {0.968379223, -1.96837822, 0.5}, 1e-6);
  rms.step(p, kGrad2);
  expect_near_all(p, {0.961856368, -1.97490129, 0.531619444}, 1e-6);
}

TEST(RmsProp, CenteredMatchesHandComputedFirstTwoSteps) {
  RmsProp rms(3, RmsPropConfig{0.01f, 0.9f, 1e-5f, 0.0f, true});
  std::vector<float> p = kStart;
  rms.step(p, kGrad1);
  expect_near_all(p, {0.966668889, -1.96666778, 0.5}, 1e-6);
  rms.step(p, kGrad2);
  expect_near_all(p, {0.959680812, -1.97336781, 0.53332963}, 1e-6);
}

TEST(RmsProp, MomentumMatchesHandComputedFirstTwoSteps) {
  {
    RmsProp rms(3, RmsPropConfig{0.01f, 0.9f, 1e-5f, 0.9f, true});
    std::vector<float> p = kStart;
    rms.step(p, kGrad1);
    expect_near_all(p, {0.966668889, -1.96666778, 0.5}, 1e-6);
    rms.step(p, kGrad2);
    expect_near_all(p, {0.929682811, -1.94336881, 0.53332963}, 1e-6);
  }
  {
    RmsProp rms(3, RmsPropConfig{0.01f, 0.9f, 1e-5f, 0.5f, false});
    std::vector<float> p = kStart;
    rms.step(p, kGrad1);
    rms.step(p, kGrad2);
    expect_near_all(p, {0.94604598, -1.9590904, 0.531619444}, 1e-6);
  }
}

// RMSProp's step is the scalar formula's float operations in their order, bit for bit, on
// the path of the instruction set in use (this test also runs with XPLORE_ISA=baseline):
// 1037 parameters (a tail past any vector width), four steps, each mode
TEST(RmsProp, StepIsTheScalarFormulaBitForBit) {
  constexpr std::size_t kN = 1037;
  for (const RmsPropConfig c : {RmsPropConfig{0.01f, 0.95f, 1e-5f, 0.0f, false}, RmsPropConfig{0.01f, 0.95f, 1e-5f, 0.0f, true},
                                RmsPropConfig{0.02f, 0.9f, 1e-4f, 0.9f, true}, RmsPropConfig{0.02f, 0.9f, 1e-4f, 0.5f, false}}) {
    RmsProp rms(kN, c);
    std::vector<float> p(kN), g(kN), want(kN), sq(kN, 0.0f), mean(kN, 0.0f), mom(kN, 0.0f);
    for (std::size_t i = 0; i < kN; ++i) p[i] = want[i] = std::cos(0.11f * static_cast<float>(i));
    for (int step = 0; step < 4; ++step) {
      for (std::size_t i = 0; i < kN; ++i) g[i] = std::sin(0.37f * static_cast<float>(i) + static_cast<float>(step)) + 0.5f * p[i];
      rms.step(p, g);
      for (std::size_t i = 0; i < kN; ++i) {
        sq[i] = c.decay * sq[i] + (1.0f - c.decay) * (g[i] * g[i]);
        float denom;
        if (c.centered) {
          mean[i] = c.decay * mean[i] + (1.0f - c.decay) * g[i];
          denom = std::sqrt(std::max(0.0f, sq[i] - mean[i] * mean[i])) + c.eps;
        } else {
          denom = std::sqrt(sq[i]) + c.eps;
        }
        if (c.momentum > 0.0f) {
          mom[i] = c.momentum * mom[i] + g[i] / denom;
          want[i] = want[i] - c.lr * mom[i];
        } else {
          want[i] = want[i] - (c.lr * g[i]) / denom;
        }
      }
      for (std::size_t i = 0; i < kN; ++i)
        ASSERT_EQ(std::memcmp(&p[i], &want[i], sizeof(float)), 0)
            << "parameter " << i << " after step " << step + 1 << ": " << p[i] << " against " << want[i] << " (centred "
            << c.centered << ", momentum " << c.momentum << ", " << isa_name(active_isa()) << ")";
    }
  }
}

// Adam's step is the scalar formula's float operations in their order, bit for bit, on the
// path in use (AVX-512, AVX2, or the baseline's Eigen blocks with XPLORE_ISA=baseline);
// the bias corrections in double, as Adam::step takes them
TEST(Adam, StepIsTheScalarFormulaBitForBit) {
  constexpr std::size_t kN = 1037;
  const AdamConfig c{3e-3f, 0.9f, 0.999f, 1e-8f};
  Adam adam(kN, c);
  std::vector<float> p(kN), g(kN), want(kN), m(kN, 0.0f), v(kN, 0.0f);
  for (std::size_t i = 0; i < kN; ++i) p[i] = want[i] = std::cos(0.11f * static_cast<float>(i));
  for (int step = 1; step <= 4; ++step) {
    for (std::size_t i = 0; i < kN; ++i) g[i] = std::sin(0.37f * static_cast<float>(i) + static_cast<float>(step)) + 0.5f * p[i];
    adam.step(p, g);
    const auto step_size = static_cast<float>(c.lr / (1.0 - std::pow(static_cast<double>(c.beta1), step)));
    const auto c2 = static_cast<float>(std::sqrt(1.0 - std::pow(static_cast<double>(c.beta2), step)));
    for (std::size_t i = 0; i < kN; ++i) {
      m[i] = c.beta1 * m[i] + (1.0f - c.beta1) * g[i];
      v[i] = c.beta2 * v[i] + (1.0f - c.beta2) * (g[i] * g[i]);
      want[i] = want[i] - (step_size * m[i]) / (std::sqrt(v[i]) / c2 + c.eps);
    }
    for (std::size_t i = 0; i < kN; ++i)
      ASSERT_EQ(std::memcmp(&p[i], &want[i], sizeof(float)), 0) << "parameter " << i << " after step " << step << ": "
                                                                << p[i] << " against " << want[i] << " ("
                                                                << isa_name(active_isa()) << ")";
  }
}

TEST(Optimisers, RejectMismatchedSpans) {
  Adam adam(3, AdamConfig{});
  std::vector<float> p(4), g(3);
  EXPECT_THROW(adam.step(p, g), std::invalid_argument);
  RmsProp rms(3, RmsPropConfig{});
  EXPECT_THROW(rms.step(p, g), std::invalid_argument);
}

// a few steps of a fixed gradient sequence
template <typename Opt>
void run_steps(Opt& opt, std::vector<float>& p, int first, int count) {
  for (int s = first; s < first + count; ++s) {
    std::vector<float> g(p.size());
    for (std::size_t i = 0; i < g.size(); ++i)
      g[i] = 0.1f * static_cast<float>(s) - 0.05f * i + p[i];
    opt.step(p, g);
  }
}

template <typename Opt, typename Config>
void check_checkpoint_continues(Config config) {
  Opt a(5, config);
  std::vector<float> pa = {0.1f, -0.2f, 0.3f, 0.4f, -0.5f};
  run_steps(a, pa, 0, 3);

  ArchiveWriter writer;
  a.save(writer, "opt");
  const std::vector<std::uint8_t> bytes = writer.serialize();
  Opt b(5, config);
  b.load(ArchiveReader::parse(bytes), "opt");
  std::vector<float> pb = pa;

  run_steps(a, pa, 3, 4);
  run_steps(b, pb, 3, 4);
  EXPECT_EQ(pa, pb);
}

TEST(Adam, CheckpointContinuesExactly) {
  check_checkpoint_continues<Adam>(AdamConfig{0.05f, 0.9f, 0.999f, 1e-8f});
  // the step counter is part of the state: a fresh optimiser would bias-correct differently
  Adam a(2, AdamConfig{});
  std::vector<float> p = {1.0f, 2.0f};
  run_steps(a, p, 0, 5);
  ArchiveWriter writer;
  a.save(writer, "adam");
  Adam b(2, AdamConfig{});
  b.load(ArchiveReader::from(writer), "adam");
  EXPECT_EQ(b.steps(), 5u);
}

TEST(RmsProp, CheckpointContinuesExactly) {
  check_checkpoint_continues<RmsProp>(RmsPropConfig{0.01f, 0.95f, 1e-5f, 0.9f, true});
  check_checkpoint_continues<RmsProp>(RmsPropConfig{0.01f, 0.95f, 1e-5f, 0.0f, false});
}

// the same steps on spans that start at different addresses give bit-identical results
template <typename Opt, typename Config>
void check_address_independent(Config config) {
  constexpr std::size_t kN = 150;
  auto run = [&](std::size_t shift) {
    std::vector<float> pbuf(kN + 16), gbuf(kN + 16);
    std::span<float> p(pbuf.data() + shift, kN), g(gbuf.data() + shift, kN);
    for (std::size_t i = 0; i < kN; ++i) p[i] = 0.01f * static_cast<float>(i) - 0.7f;
    Opt opt(kN, config);
    for (int s = 0; s < 3; ++s) {
      for (std::size_t i = 0; i < kN; ++i) g[i] = std::sin(0.37f * i + s) + 0.5f * p[i];
      opt.step(p, g);
    }
    return std::vector<float>(p.begin(), p.end());
  };
  const std::vector<float> base = run(0);
  for (std::size_t shift = 1; shift < 16; ++shift) EXPECT_EQ(run(shift), base) << "shift " << shift;
}

TEST(Optimisers, ResultsDoNotDependOnBufferAddresses) {
  check_address_independent<Adam>(AdamConfig{1e-2f, 0.9f, 0.999f, 1e-8f});
  check_address_independent<RmsProp>(RmsPropConfig{1e-2f, 0.95f, 1e-5f, 0.9f, true});
}

TEST(Optimisers, LoadRejectsOtherSizes) {
  Adam a(3, AdamConfig{});
  ArchiveWriter writer;
  a.save(writer, "adam");
  Adam b(4, AdamConfig{});
  EXPECT_THROW(b.load(ArchiveReader::from(writer), "adam"), ArchiveError);
}

}  // namespace
}  // namespace xplore::nn
