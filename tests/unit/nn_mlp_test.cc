// SPDX-License-Identifier: MIT
// Mlp: forward against a double-precision reference, backward against finite differences,
// grouped inference, a small regression fit, target updates, checkpoints, and no heap
// allocation once the layers (and the optimisers, CEM and running stats) are warm.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "xplore/archive.h"
#include "xplore/nn/cem.h"
#include "xplore/nn/mlp.h"
#include "xplore/nn/optim.h"
#include "xplore/rng.h"
#include "xplore/stats.h"

#include "support/count_allocations.h"

namespace xplore::nn {
namespace {

double activate(Activation a, double x) {
  switch (a) {
    case Activation::identity:
      return x;
    case Activation::relu:
      return x > 0.0 ? x : 0.0;
    case Activation::tanh:
      return std::tanh(x);
    case Activation::sigmoid:
      return 1.0 / (1.0 + std::exp(-x));
  }
  return x;
}

// forward in double straight from the parameter buffer: W_l is out x in row-major, then b_l
std::vector<double> reference_forward(const Mlp& net, Activation hidden, Activation output,
                                      const std::vector<double>& x, int rows) {
  const std::vector<int>& sizes = net.sizes();
  std::span<const float> p = net.params();
  std::vector<double> cur = x;
  std::size_t offset = 0;
  for (std::size_t l = 0; l + 1 < sizes.size(); ++l) {
    const int in = sizes[l], out = sizes[l + 1];
    const std::size_t w = offset, b = offset + static_cast<std::size_t>(in) * out;
    std::vector<double> next(static_cast<std::size_t>(rows) * out);
    for (int r = 0; r < rows; ++r)
      for (int o = 0; o < out; ++o) {
        double s = p[b + o];
        for (int i = 0; i < in; ++i) s += p[w + o * in + i] * cur[r * in + i];
        next[r * out + o] = activate(l + 2 == sizes.size() ? output : hidden, s);
      }
    offset = b + out;
    cur = std::move(next);
  }
  return cur;
}

double weighted_sum(const std::vector<double>& y, const std::vector<float>& c) {
  double s = 0.0;
  for (std::size_t i = 0; i < y.size(); ++i) s += y[i] * c[i];
  return s;
}

std::vector<float> random_vector(std::size_t n, Rng& rng, float scale = 1.0f) {
  std::vector<float> v(n);
  for (float& x : v) x = scale * rng.uniform(-1.0f, 1.0f);
  return v;
}

const char* name(Activation a) {
  switch (a) {
    case Activation::identity:
      return "identity";
    case Activation::relu:
      return "relu";
    case Activation::tanh:
      return "tanh";
    case Activation::sigmoid:
      return "sigmoid";
  }
  return "?";
}

TEST(Mlp, LayoutIsOutByInRowMajorThenBias) {
  Mlp net({2, 3}, Activation::relu, Activation::identity);
  EXPECT_EQ(net.num_params(), 9u);
  const float w[6] = {1, 2, 3, 4, 5, 6};
  std::copy_n(w, 6, net.weight(0).begin());
  net.bias(0)[0] = 0.1f;
  net.bias(0)[1] = 0.2f;
  net.bias(0)[2] = 0.3f;
  EXPECT_EQ(net.params()[6], 0.1f);  // bias right after the weight
  const float x[2] = {1.0f, -1.0f};
  std::span<const float> y = net.forward(x, 1);
  ASSERT_EQ(y.size(), 3u);
  EXPECT_FLOAT_EQ(y[0], -0.9f);
  EXPECT_FLOAT_EQ(y[1], -0.8f);
  EXPECT_FLOAT_EQ(y[2], -0.7f);
}

TEST(Mlp, InitIsDeterministicAndBounded) {
  Mlp a({5, 8, 3}, Activation::relu), b({5, 8, 3}, Activation::relu),
      c({5, 8, 3}, Activation::relu);
  Rng r1(42), r2(42), r3(43);
  a.init(r1);
  b.init(r2);
  c.init(r3);
  EXPECT_TRUE(std::equal(a.params().begin(), a.params().end(), b.params().begin()));
  EXPECT_FALSE(std::equal(a.params().begin(), a.params().end(), c.params().begin()));
  const float bound0 = 1.0f / std::sqrt(5.0f), bound1 = 1.0f / std::sqrt(8.0f);
  for (float w : a.weight(0)) EXPECT_LE(std::abs(w), bound0);
  for (float w : a.bias(0)) EXPECT_LE(std::abs(w), bound0);
  for (float w : a.weight(1)) EXPECT_LE(std::abs(w), bound1);
  for (float w : a.bias(1)) EXPECT_LE(std::abs(w), bound1);
  // the second layer's bound is tighter; some first-layer weight should exceed it
  float widest = 0.0f;
  for (float w : a.weight(0)) widest = std::max(widest, std::abs(w));
  EXPECT_GT(widest, bound1);
}

TEST(Mlp, RejectsBadShapes) {
  EXPECT_THROW(Mlp({4}, Activation::relu), std::invalid_argument);
  EXPECT_THROW(Mlp({4, 0, 1}, Activation::relu), std::invalid_argument);
  Mlp net({2, 2}, Activation::relu);
  EXPECT_THROW(net.backward(nullptr), std::logic_error);  // no forward yet
}

// backward's parameter and input gradients against central differences of a double
// reference forward, for every hidden activation and two output activations
TEST(Mlp, BackwardMatchesFiniteDifferences) {
  const Activation all[] = {Activation::identity, Activation::relu, Activation::tanh,
                            Activation::sigmoid};
  constexpr int kRows = 4;
  for (Activation hidden : all) {
    for (Activation output : {Activation::identity, hidden}) {
      SCOPED_TRACE(std::string("hidden ") + name(hidden) + ", output " + name(output));
      Mlp net({3, 7, 5, 2}, hidden, output);
      Rng rng(100 + static_cast<int>(hidden) * 10 + static_cast<int>(output));
      net.init(rng);
      const std::vector<float> x = random_vector(kRows * 3, rng, 2.0f);
      const std::vector<float> c = random_vector(kRows * 2, rng);  // L = sum c * y
      std::vector<double> xd(x.begin(), x.end());

      // forward agrees with the reference
      std::span<const float> y = net.forward(x.data(), kRows);
      const std::vector<double> ref = reference_forward(net, hidden, output, xd, kRows);
      for (std::size_t i = 0; i < ref.size(); ++i) ASSERT_NEAR(y[i], ref[i], 1e-5);

      net.zero_grad();
      std::vector<float> dx(x.size());
      net.backward(c.data(), dx.data());

      // parameters: nudge the float parameter, difference in double
      constexpr double kStep = 1e-3;
      for (std::size_t i = 0; i < net.num_params(); ++i) {
        const float saved = net.params()[i];
        net.params()[i] = saved + static_cast<float>(kStep);
        const double up = weighted_sum(reference_forward(net, hidden, output, xd, kRows), c);
        net.params()[i] = saved - static_cast<float>(kStep);
        const double down = weighted_sum(reference_forward(net, hidden, output, xd, kRows), c);
        net.params()[i] = saved;
        const double h = (static_cast<double>(saved + static_cast<float>(kStep)) -
                          static_cast<double>(saved - static_cast<float>(kStep)));
        const double numeric = (up - down) / h;
        ASSERT_NEAR(net.grads()[i], numeric, 2e-4 + 2e-3 * std::abs(numeric)) << "param " << i;
      }
      // inputs
      for (std::size_t i = 0; i < x.size(); ++i) {
        std::vector<double> xp = xd, xm = xd;
        xp[i] += kStep;
        xm[i] -= kStep;
        const double numeric =
            (weighted_sum(reference_forward(net, hidden, output, xp, kRows), c) -
             weighted_sum(reference_forward(net, hidden, output, xm, kRows), c)) /
            (2 * kStep);
        ASSERT_NEAR(dx[i], numeric, 2e-4 + 2e-3 * std::abs(numeric)) << "input " << i;
      }
    }
  }
}

TEST(Mlp, BackwardAccumulatesAndZeroGradClears) {
  Mlp net({4, 6, 3}, Activation::tanh);
  Rng rng(3);
  net.init(rng);
  const std::vector<float> x = random_vector(5 * 4, rng), dy = random_vector(5 * 3, rng);
  net.forward(x.data(), 5);
  net.zero_grad();
  net.backward(dy.data());
  const std::vector<float> once(net.grads().begin(), net.grads().end());
  net.backward(dy.data());
  for (std::size_t i = 0; i < once.size(); ++i) EXPECT_FLOAT_EQ(net.grads()[i], 2.0f * once[i]);
  net.zero_grad();
  for (float g : net.grads()) EXPECT_EQ(g, 0.0f);
}

// forward_grouped over [group_x | row_x] equals forward over the concatenated rows
void check_grouped(std::vector<int> sizes, Activation hidden, Activation output, int group_dim,
                   int groups, int rows_per_group) {
  SCOPED_TRACE("group_dim " + std::to_string(group_dim) + ", " + std::to_string(groups) + "x" +
               std::to_string(rows_per_group));
  Mlp net(sizes, hidden, output);
  Rng rng(17);
  net.init(rng);
  const int in = sizes.front(), row_dim = in - group_dim, rows = groups * rows_per_group;
  const std::vector<float> gx = random_vector(static_cast<std::size_t>(groups) * group_dim, rng);
  const std::vector<float> rx = random_vector(static_cast<std::size_t>(rows) * row_dim, rng);
  std::vector<float> full(static_cast<std::size_t>(rows) * in);
  for (int r = 0; r < rows; ++r) {
    const int g = r / rows_per_group;
    std::copy_n(gx.data() + g * group_dim, group_dim, full.data() + r * in);
    std::copy_n(rx.data() + r * row_dim, row_dim, full.data() + r * in + group_dim);
  }
  std::span<const float> plain = net.forward(full.data(), rows);
  const std::vector<float> expected(plain.begin(), plain.end());
  std::span<const float> grouped =
      net.forward_grouped(gx.data(), groups, group_dim, rx.data(), rows_per_group);
  ASSERT_EQ(grouped.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i)
    ASSERT_NEAR(grouped[i], expected[i], 1e-5 * (1.0 + std::abs(expected[i]))) << "value " << i;
  // the plain forward's output (and backward state) is untouched
  EXPECT_TRUE(std::equal(plain.begin(), plain.end(), expected.begin()));
}

TEST(Mlp, ForwardGroupedEqualsForwardOnConcatenatedInputs) {
  check_grouped({5, 16, 16, 3}, Activation::relu, Activation::identity, 3, 4, 7);
  check_grouped({23, 64, 64, 1}, Activation::relu, Activation::identity, 17, 8, 64);
  check_grouped({6, 9, 2}, Activation::tanh, Activation::sigmoid, 6, 3, 5);  // all shared
  check_grouped({6, 9, 2}, Activation::tanh, Activation::tanh, 0, 3, 5);     // none shared
  check_grouped({4, 1}, Activation::relu, Activation::tanh, 2, 1, 33);       // one layer
  check_grouped({7, 32, 32, 1}, Activation::sigmoid, Activation::identity, 4, 1, 100);
  // several chunks of rows, with chunk edges inside a group
  check_grouped({7, 32, 32, 2}, Activation::relu, Activation::identity, 4, 5, 100);
  check_grouped({4, 3}, Activation::relu, Activation::identity, 1, 3, 150);
  // one output folded into the last hidden layer's stores: after three hidden layers, over
  // a linear hidden layer, and with a squashed output
  check_grouped({7, 32, 40, 24, 1}, Activation::relu, Activation::identity, 4, 5, 100);
  check_grouped({7, 32, 32, 1}, Activation::identity, Activation::tanh, 4, 3, 70);
}

// forward_grouped's chunks, slices and the threads that take them change no bit: one
// chunk with its slices shared (CEM acting), many chunks, a chunk of one group, groups
// narrower than a slice, a folded output and a deeper network
TEST(Mlp, ForwardGroupedGivesTheSameBitsAtAnyThreadCount) {
  struct Case {
    std::vector<int> sizes;
    Activation hidden;
    int groups, rows_per_group;
  };
  for (const Case& c : {Case{{23, 256, 256, 1}, Activation::relu, 1, 64}, Case{{23, 256, 256, 1}, Activation::relu, 40, 64},
                        Case{{23, 64, 64, 1}, Activation::relu, 3, 100}, Case{{23, 48, 48, 1}, Activation::tanh, 60, 7},
                        Case{{23, 32, 40, 24, 2}, Activation::relu, 9, 50}}) {
    Mlp net(c.sizes, c.hidden);
    Rng rng(31);
    net.init(rng);
    const std::vector<float> gx = random_vector(static_cast<std::size_t>(c.groups) * 17, rng);
    const std::vector<float> rx = random_vector(static_cast<std::size_t>(c.groups) * c.rows_per_group * 6, rng);
    std::vector<float> one;
    for (int threads : {1, 2, 3}) {
      net.set_threads(threads);
      const auto y = net.forward_grouped(gx.data(), c.groups, 17, rx.data(), c.rows_per_group);
      if (threads == 1) one.assign(y.begin(), y.end());
      else EXPECT_TRUE(std::equal(y.begin(), y.end(), one.begin(), one.end()))
          << c.groups << " groups of " << c.rows_per_group << " at " << threads << " threads";
    }
  }
}

// forward_grouped keeps nothing of the weights between calls: one chunk reads them in
// place, several pack them per call, and either way a changed weight is seen at once
TEST(Mlp, GroupedForwardSeesTheCurrentWeightsOnEveryCall) {
  for (const int samples : {32, 200}) {  // 4 groups: 128 rows in one chunk, 800 rows in four
    Mlp net({23, 64, 64, 1}, Activation::relu);
    Rng rng(12);
    net.init(rng);
    const std::vector<float> states = random_vector(4 * 17, rng), actions = random_vector(4 * samples * 6, rng);
    auto scores = [&](Mlp& m) {
      const auto q = m.forward_grouped(states.data(), 4, 17, actions.data(), samples);
      return std::vector<float>(q.begin(), q.end());
    };
    const auto before = scores(net);
    EXPECT_EQ(scores(net), before) << samples;
    net.params()[net.params().size() / 2] += 1.0f;
    const auto changed = scores(net);
    EXPECT_NE(changed, before) << samples;
    Mlp fresh({23, 64, 64, 1}, Activation::relu);
    fresh.copy_from(net);
    EXPECT_EQ(scores(fresh), changed) << samples;
  }
}

// The shapes the grouped forward's tests share: one chunk with its slices (CEM acting),
// many chunks, groups cut by chunk edges, groups narrower than a slice, a deeper network
struct GroupedCase {
  std::vector<int> sizes;
  Activation hidden;
  int groups, rows_per_group;
};
const std::vector<GroupedCase>& grouped_cases() {
  static const std::vector<GroupedCase> cases = {
      {{23, 256, 256, 1}, Activation::relu, 1, 64},  {{23, 256, 256, 1}, Activation::relu, 40, 64},
      {{23, 64, 64, 1}, Activation::relu, 3, 100},   {{23, 48, 48, 1}, Activation::tanh, 60, 7},
      {{23, 48, 48, 1}, Activation::relu, 5, 20},    {{23, 32, 40, 24, 1}, Activation::relu, 9, 50},
      {{23, 32, 40, 24, 1}, Activation::relu, 1, 90},  {{23, 48, 48, 1}, Activation::relu, 2, 35}};
  return cases;
}
std::string trace_of(const GroupedCase& c) {
  return std::to_string(c.groups) + " groups of " + std::to_string(c.rows_per_group);
}
// the case's network, initialised from rng
Mlp network_of(const GroupedCase& c, Rng& rng) {
  Mlp net(c.sizes, c.hidden);
  net.init(rng);
  return net;
}

// begin_grouped_parts' parts, computed one at a time by forward_grouped_part in any order
// and by any worker, give forward_grouped's values bit for bit
TEST(Mlp, GroupedPartsGiveForwardGroupedBits) {
  for (const GroupedCase& c : grouped_cases()) {
    SCOPED_TRACE(trace_of(c));
    Rng rng(31);
    Mlp net = network_of(c, rng);
    const int rows = c.groups * c.rows_per_group;
    const std::vector<float> gx = random_vector(static_cast<std::size_t>(c.groups) * 17, rng);
    const std::vector<float> rx = random_vector(static_cast<std::size_t>(rows) * 6, rng);
    const auto whole = net.forward_grouped(gx.data(), c.groups, 17, rx.data(), c.rows_per_group);
    const std::vector<float> expected(whole.begin(), whole.end());
    for (int workers : {1, 3}) {
      const std::span<const int> starts = net.begin_grouped_parts(workers, c.groups, 17, c.rows_per_group);
      ASSERT_GE(starts.size(), 2u);
      EXPECT_EQ(starts.front(), 0);
      EXPECT_EQ(starts.back(), rows);
      if (rows > 256) {
        EXPECT_EQ(starts[1], 256) << "more than one chunk: the parts are forward_grouped's chunks";
      }
      const std::vector<int> parts(starts.begin(), starts.end());
      std::vector<float> out(expected.size(), std::nanf(""));
      for (std::size_t p = parts.size() - 1; p-- > 0;)  // last part first
        net.forward_grouped_part(static_cast<int>(p) % workers, gx.data(), 17, rx.data(), c.rows_per_group, parts[p],
                                 parts[p + 1] - parts[p], out.data() + parts[p]);
      EXPECT_EQ(out, expected) << workers << " workers";
    }
  }
}

TEST(Mlp, GroupedPartsNeedTheirWorkersMadeReady) {
  Mlp net({23, 32, 32, 1}, Activation::relu);
  Rng rng(2);
  net.init(rng);
  const std::vector<float> gx = random_vector(17, rng), rx = random_vector(64 * 6, rng);
  std::vector<float> out(64);
  try {
    net.forward_grouped_part(0, gx.data(), 17, rx.data(), 64, 0, 32, out.data());
    ADD_FAILURE() << "a part before begin_grouped_parts ran";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("begin_grouped_parts"), std::string::npos) << e.what();
  }
  net.begin_grouped_parts(2, 1, 17, 64);
  EXPECT_THROW(net.forward_grouped_part(2, gx.data(), 17, rx.data(), 64, 0, 32, out.data()), std::logic_error);
  net.forward_grouped_part(1, gx.data(), 17, rx.data(), 64, 0, 32, out.data());
  // a forward_grouped in between takes the workers' scratch back
  net.forward_grouped(gx.data(), 1, 17, rx.data(), 64);
  EXPECT_THROW(net.forward_grouped_part(0, gx.data(), 17, rx.data(), 64, 0, 32, out.data()), std::logic_error);
  EXPECT_THROW(net.begin_grouped_parts(0, 1, 17, 64), std::invalid_argument);
  EXPECT_THROW(net.begin_grouped_parts(1, 1, 24, 64), std::invalid_argument);
}

// CEM over a critic gives the bits of CEM with a score function calling forward_grouped,
// at 1, 2 and 3 threads (the parts' sampling and scoring shared among the Cem's threads)
TEST(Cem, MaximizeCriticGivesMaximizeOverForwardGroupedBits) {
  for (const GroupedCase& c : grouped_cases()) {
    SCOPED_TRACE(trace_of(c));
    Rng rng(8);
    Mlp critic = network_of(c, rng);
    const std::vector<float> states = random_vector(static_cast<std::size_t>(c.groups) * 17, rng);
    const CemConfig config{.samples = c.rows_per_group, .elites = std::min(6, c.rows_per_group), .iterations = 3};
    Cem reference(6, config);
    const CemScoreFn score = [&](const float* cand, int rows, float* scores) {
      const auto q = critic.forward_grouped(states.data(), rows / c.rows_per_group, 17, cand, c.rows_per_group);
      std::copy(q.begin(), q.end(), scores);
    };
    std::vector<float> expected(static_cast<std::size_t>(c.groups) * 6);
    Rng r1(40);
    reference.maximize(c.groups, r1, score, expected.data());
    for (int threads : {1, 2, 3}) {
      Cem cem(6, config);
      cem.set_threads(threads);
      std::vector<float> out(expected.size(), std::nanf(""));
      Rng r2(40);
      cem.maximize_critic(c.groups, r2, critic, states.data(), out.data());
      EXPECT_EQ(out, expected) << threads << " threads";
      EXPECT_EQ(r2.next_u64(), r1.peek_u64(0)) << "the same draws taken";
    }
    // a critic whose every score is NaN: NaN counts as -inf in both, ties to the first
    critic.params().back() = std::nanf("");  // the output bias
    Rng r3(41), r4(41);
    reference.maximize(c.groups, r3, score, expected.data());
    Cem cem(6, config);
    cem.set_threads(2);
    std::vector<float> out(expected.size());
    cem.maximize_critic(c.groups, r4, critic, states.data(), out.data());
    ASSERT_FALSE(std::isnan(expected[0]));
    EXPECT_EQ(out, expected) << "NaN scores";
  }
}

TEST(Cem, MaximizeCriticRejectsANetworkThatIsNotACritic) {
  Cem cem(6, CemConfig{});
  Rng rng(1);
  std::vector<float> states(17), out(6);
  Mlp two_outputs({23, 16, 2}, Activation::relu), too_narrow({4, 16, 1}, Activation::relu);
  two_outputs.init(rng);
  too_narrow.init(rng);
  for (Mlp* net : {&two_outputs, &too_narrow}) {
    try {
      cem.maximize_critic(1, rng, *net, states.data(), out.data());
      ADD_FAILURE() << "no error";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("expected a critic"), std::string::npos) << e.what();
    }
  }
}

TEST(Mlp, AdamFitsSine) {
  constexpr int kPoints = 128;
  std::vector<float> x(kPoints), target(kPoints);
  for (int i = 0; i < kPoints; ++i) {
    x[i] = -2.0f + 4.0f * static_cast<float>(i) / (kPoints - 1);
    target[i] = std::sin(x[i]);
  }
  auto train = [&] {
    Mlp net({1, 32, 32, 1}, Activation::tanh);
    Rng rng(2024);
    net.init(rng);
    Adam adam(net.num_params(), AdamConfig{1e-2f, 0.9f, 0.999f, 1e-8f});
    std::vector<float> dy(kPoints);
    double mse = 0.0;
    for (int step = 0; step < 1000; ++step) {
      std::span<const float> y = net.forward(x.data(), kPoints);
      mse = 0.0;
      for (int i = 0; i < kPoints; ++i) {
        const float e = y[i] - target[i];
        mse += static_cast<double>(e) * e / kPoints;
        dy[i] = 2.0f * e / kPoints;
      }
      net.zero_grad();
      net.backward(dy.data());
      adam.step(net.params(), net.grads());
    }
    return std::make_pair(mse, std::vector<float>(net.params().begin(), net.params().end()));
  };
  const auto [mse, params] = train();
  EXPECT_LT(mse, 1e-2);
  const auto [mse_again, params_again] = train();
  EXPECT_EQ(mse, mse_again);
  EXPECT_EQ(params, params_again);
}

// Eigen would run unaligned heads and tails through scalar code with other rounding; the
// layers must give bit-identical results wherever their buffers start
TEST(Mlp, ActivationsDoNotDependOnBufferAddresses) {
  Rng rng(12);
  const std::vector<float> values = random_vector(203, rng, 4.0f);
  for (Activation act : {Activation::relu, Activation::tanh, Activation::sigmoid}) {
    SCOPED_TRACE(name(act));
    std::vector<float> base = values;
    apply_activation(act, base);
    std::vector<float> buffer(values.size() + 16);
    for (int shift = 1; shift < 16; ++shift) {
      std::copy(values.begin(), values.end(), buffer.begin() + shift);
      std::span<float> view(buffer.data() + shift, values.size());
      apply_activation(act, view);
      EXPECT_TRUE(std::equal(base.begin(), base.end(), view.begin())) << "shift " << shift;
    }
  }
}

TEST(Mlp, CopyAndSoftUpdate) {
  Mlp a({3, 4, 2}, Activation::relu), b({3, 4, 2}, Activation::relu);
  Rng r1(1), r2(2);
  a.init(r1);
  b.init(r2);
  const std::vector<float> pa(a.params().begin(), a.params().end());
  const std::vector<float> pb(b.params().begin(), b.params().end());

  a.soft_update_from(b, 0.25f);
  for (std::size_t i = 0; i < pa.size(); ++i)
    EXPECT_NEAR(a.params()[i], 0.75f * pa[i] + 0.25f * pb[i], 1e-7f);
  a.soft_update_from(b, 1.0f);
  for (std::size_t i = 0; i < pa.size(); ++i) EXPECT_EQ(a.params()[i], pb[i]);

  Mlp c({3, 4, 2}, Activation::relu);
  c.copy_from(a);
  EXPECT_TRUE(std::equal(c.params().begin(), c.params().end(), a.params().begin()));
  c.soft_update_from(b, 0.0f);
  EXPECT_TRUE(std::equal(c.params().begin(), c.params().end(), pb.begin()));

  Mlp other({3, 5, 2}, Activation::relu);
  EXPECT_THROW(other.copy_from(a), std::invalid_argument);
  EXPECT_THROW(other.soft_update_from(a, 0.5f), std::invalid_argument);
}

// a few Adam steps on a fixed regression batch
void train_steps(Mlp& net, Adam& adam, const std::vector<float>& x, const std::vector<float>& t,
                 int rows, int steps) {
  std::vector<float> dy(t.size());
  for (int s = 0; s < steps; ++s) {
    std::span<const float> y = net.forward(x.data(), rows);
    for (std::size_t i = 0; i < t.size(); ++i) dy[i] = y[i] - t[i];
    net.zero_grad();
    net.backward(dy.data());
    adam.step(net.params(), net.grads());
  }
}

TEST(Mlp, SaveLoadRoundTripContinuesIdentically) {
  constexpr int kRows = 16;
  Rng rng(9);
  const std::vector<float> x = random_vector(kRows * 4, rng), t = random_vector(kRows * 2, rng);
  Mlp net({4, 16, 16, 2}, Activation::relu);
  net.init(rng);
  Adam adam(net.num_params(), AdamConfig{});
  train_steps(net, adam, x, t, kRows, 5);

  ArchiveWriter writer;
  net.save(writer, "critic");
  adam.save(writer, "critic_adam");
  const ArchiveReader reader = ArchiveReader::parse(writer.serialize());

  Mlp loaded({4, 16, 16, 2}, Activation::relu);
  Rng other(77);
  loaded.init(other);
  Adam loaded_adam(loaded.num_params(), AdamConfig{});
  loaded.load(reader, "critic");
  loaded_adam.load(reader, "critic_adam");

  std::span<const float> y1 = net.forward(x.data(), kRows);
  const std::vector<float> out1(y1.begin(), y1.end());
  std::span<const float> y2 = loaded.forward(x.data(), kRows);
  EXPECT_TRUE(std::equal(out1.begin(), out1.end(), y2.begin()));

  train_steps(net, adam, x, t, kRows, 5);
  train_steps(loaded, loaded_adam, x, t, kRows, 5);
  EXPECT_TRUE(std::equal(net.params().begin(), net.params().end(), loaded.params().begin()));
}

TEST(Mlp, LoadRejectsAnotherShapeWithBothShapesInTheMessage) {
  Mlp net({4, 16, 16, 2}, Activation::relu);
  ArchiveWriter writer;
  net.save(writer, "critic");
  const ArchiveReader reader = ArchiveReader::from(writer);

  Mlp smaller({4, 16, 2}, Activation::relu);
  try {
    smaller.load(reader, "critic");
    FAIL() << "expected an ArchiveError";
  } catch (const ArchiveError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("4-16-16-2"), std::string::npos) << what;
    EXPECT_NE(what.find("4-16-2"), std::string::npos) << what;
    EXPECT_NE(what.find("critic"), std::string::npos) << what;
  }
  Mlp other_activation({4, 16, 16, 2}, Activation::tanh);
  EXPECT_THROW(other_activation.load(reader, "critic"), ArchiveError);
  EXPECT_THROW(net.load(reader, "actor"), ArchiveError);
}

#if defined(XPLORE_COUNT_ALLOCS)
TEST(NoAllocation, WarmLayersOptimisersCemAndStatsAllocateNothing) {
  constexpr int kState = 17, kAction = 6, kBatch = 64, kSamples = 32;
  Mlp critic({kState + kAction, 256, 256, 1}, Activation::relu);
  Rng rng(5);
  critic.init(rng);
  Adam adam(critic.num_params(), AdamConfig{});
  RmsProp rms(critic.num_params(), RmsPropConfig{});
  Cem cem(kAction, CemConfig{kSamples, 4, 2, 1.0f});
  RunningMeanStd stats(kState + kAction);
  const std::vector<float> x = random_vector(kBatch * (kState + kAction), rng);
  const std::vector<float> dy = random_vector(kBatch, rng);
  const std::vector<float> states = random_vector(kBatch * kState, rng);
  std::vector<float> dx(x.size()), actions(kBatch * kAction);
  const CemScoreFn score = [&](const float* cand, int rows, float* scores) {
    std::span<const float> q =
        critic.forward_grouped(states.data(), rows / kSamples, kState, cand, kSamples);
    std::copy(q.begin(), q.end(), scores);
  };

  auto work = [&](int rows) {
    critic.forward(x.data(), rows);
    critic.zero_grad();
    critic.backward(dy.data(), dx.data());
    adam.step(critic.params(), critic.grads());
    rms.step(critic.params(), critic.grads());
    cem.maximize(rows, rng, score, actions.data());
    cem.maximize_critic(rows, rng, critic, states.data(), actions.data());
    critic.forward_grouped(states.data(), 1, kState, actions.data(), rows);
    stats.update(x.data(), static_cast<std::size_t>(rows));
  };
  work(kBatch);  // warm-up at the largest size

  g_allocs = 0;
  g_counting = true;
  work(kBatch);
  work(kBatch / 2 + 3);  // a smaller batch reuses the buffers
  g_counting = false;
  EXPECT_EQ(g_allocs.load(), 0);
}

TEST(NoAllocation, WarmGroupedForwardAllocatesNothingWhicheverThreadTakesWhichChunk) {
  // 2 and 3 threads share the chunks of 10 groups of 100 candidates (chunks of 256 rows
  // cut through groups, so a chunk holds 3 or 4 of them) and 64 groups of 32: the pool
  // hands the chunks out as the threads come, so each call can give a thread a chunk of
  // another shape than before, and one warm-up call must have sized every thread's scratch.
  // 100 calls of each, 1200 chunks for each thread count (300 calls cost 28 s of the suite)
  Mlp critic({23, 256, 256, 1}, Activation::relu);
  Rng rng(6);
  critic.init(rng);
  const std::vector<float> states = random_vector(64 * 17, rng), actions = random_vector(64 * 32 * 6, rng);
  // and CEM over the critic, whose threads take its parts: acting on one state (two
  // slices) and 16 states (two chunks)
  Cem acting(6, CemConfig{64, 6, 2, 1.0f}), targets(6, CemConfig{32, 4, 2, 1.0f});
  std::vector<float> best(64 * 6);
  for (int threads : {2, 3}) {
    critic.set_threads(threads);
    acting.set_threads(threads);
    targets.set_threads(threads);
    auto work = [&] {
      critic.forward_grouped(states.data(), 10, 17, actions.data(), 100);
      critic.forward_grouped(states.data(), 64, 17, actions.data(), 32);
      acting.maximize_critic(1, rng, critic, states.data(), best.data());
      targets.maximize_critic(16, rng, critic, states.data(), best.data());
    };
    work();
    g_allocs = 0;
    g_counting = true;
    for (int call = 0; call < 100; ++call) work();
    g_counting = false;
    EXPECT_EQ(g_allocs.load(), 0) << threads << " threads";
  }
}
#endif

}  // namespace
}  // namespace xplore::nn
