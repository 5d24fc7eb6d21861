// SPDX-License-Identifier: MIT
// Unit tests of the SDK's RND module (xplore/bonus/rnd.h) and the rnd-v1 explorer: novelty
// falls where the predictor trained, clipping, the intrinsic-return scale, shaping,
// save/load, noise and registration.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "explorers/rnd/rnd_explorer.h"
#include "xplore/bonus/rnd.h"
#include "xplore/plugin.h"
#include "xplore/replay.h"

extern "C" const xplore::PluginDescriptor* xplore_plugin_descriptor();

// ---- allocation counting (glibc: the executable's malloc wins over libc's) ------------

#include "support/count_allocations.h"
#ifdef XPLORE_COUNT_ALLOCS
#define RND_COUNT_ALLOCS 1
#endif

namespace xplore::rnd {
namespace {

using bonus::IntrinsicReturnScale;
using bonus::RndBonus;
using bonus::RndConfig;

// A learner whose greedy action is a fixed vector; counts how often it was asked.
class FixedLearner : public Learner {
 public:
  explicit FixedLearner(std::vector<float> greedy) : greedy_(std::move(greedy)) {}
  void act(std::span<const float>, ActMode mode, std::span<float> action) override {
    ++calls;
    EXPECT_EQ(mode, ActMode::greedy);
    for (std::size_t i = 0; i < action.size(); ++i) action[i] = greedy_[i];
  }
  void update(const Batch&) override {}
  void td_error(const Batch& b, std::span<float> out) override { std::fill_n(out.begin(), b.size(), 0.0f); }
  void save(ArchiveWriter&) const override {}
  void load(const ArchiveReader&) override {}
  int calls = 0;

 private:
  std::vector<float> greedy_;
};

// a small network keeps the tests fast; the shapes are what the module is about, not the sizes
RndConfig small_config() {
  RndConfig c;
  c.hidden = 64;
  c.layers = 2;
  c.output = 32;
  c.lr = 1e-3f;
  return c;
}

ExplorerContext make_context(Space action, Learner* learner, std::uint64_t seed = 7, std::size_t obs_dim = 3) {
  ExplorerContext ctx;
  ctx.spec.observation = Space::box(obs_dim, -10.0f, 10.0f);
  ctx.spec.action = std::move(action);
  ctx.spec.max_episode_steps = 100;
  ctx.learner = learner;
  ctx.rng = Rng(seed);
  ctx.batch_size = 16;
  return ctx;
}

RndExplorer::Config small_explorer_config() {
  RndExplorer::Config c;
  c.rnd = small_config();
  c.beta = 0.5;
  return c;
}

// rows x dim standard normal values
std::vector<float> normal_rows(Rng& rng, std::size_t rows, std::size_t dim) {
  std::vector<float> x(rows * dim);
  for (float& v : x) v = rng.normal();
  return x;
}

// ---- the module ----

TEST(RndBonus, ErrorFallsWhereTrainedAndStaysHighElsewhere) {
  RndBonus rnd(4, small_config(), Rng(1));
  Rng data(2);
  const auto background = normal_rows(data, 500, 4);
  rnd.observe(background.data(), 500);

  // a batch of copies of one familiar observation, and a novel one far from it
  const std::vector<float> familiar = {0.5f, -0.3f, 0.2f, 0.1f};
  const std::vector<float> novel = {-2.5f, 2.0f, -1.8f, 2.2f};
  std::vector<float> batch;
  for (int i = 0; i < 32; ++i) batch.insert(batch.end(), familiar.begin(), familiar.end());

  float familiar_before = 0, novel_before = 0;
  rnd.error(familiar.data(), 1, &familiar_before);
  rnd.error(novel.data(), 1, &novel_before);
  ASSERT_GT(familiar_before, 0.0f);
  for (int step = 0; step < 300; ++step) rnd.train(batch.data(), 32);
  float familiar_after = 0, novel_after = 0;
  rnd.error(familiar.data(), 1, &familiar_after);
  rnd.error(novel.data(), 1, &novel_after);

  EXPECT_LT(familiar_after, 0.01f * familiar_before) << "the error of a trained-on observation must collapse";
  EXPECT_GT(novel_after, 0.3f * novel_before) << "a novel observation keeps most of its error";
  EXPECT_GT(novel_after, 100.0f * familiar_after);
  EXPECT_EQ(rnd.train_steps(), 300u);
}

TEST(RndBonus, TrainReturnsTheMeanErrorBeforeTheStep) {
  RndBonus rnd(3, small_config(), Rng(4));
  Rng data(5);
  const auto x = normal_rows(data, 8, 3);
  rnd.observe(x.data(), 8);
  std::vector<float> errors(8);
  rnd.error(x.data(), 8, errors.data());
  double mean = 0;
  for (float e : errors) mean += e;
  mean /= 8;
  EXPECT_NEAR(rnd.train(x.data(), 8), mean, 1e-5 * mean);
  std::vector<float> after(8);
  rnd.error(x.data(), 8, after.data());
  EXPECT_NE(after, errors) << "train must change the predictor";
}

TEST(RndBonus, TargetIsFixedAndOnlyThePredictorLearns) {
  RndBonus rnd(3, small_config(), Rng(6));
  const std::vector<float> target_before(rnd.target().params().begin(), rnd.target().params().end());
  const std::vector<float> predictor_before(rnd.predictor().params().begin(), rnd.predictor().params().end());
  EXPECT_NE(target_before, predictor_before) << "target and predictor must start from different draws";
  Rng data(7);
  const auto x = normal_rows(data, 16, 3);
  rnd.observe(x.data(), 16);
  for (int i = 0; i < 5; ++i) rnd.train(x.data(), 16);
  EXPECT_EQ(std::vector<float>(rnd.target().params().begin(), rnd.target().params().end()), target_before);
  EXPECT_NE(std::vector<float>(rnd.predictor().params().begin(), rnd.predictor().params().end()), predictor_before);
}

TEST(RndBonus, NormalisationStandardisesAndClips) {
  RndConfig c = small_config();
  c.obs_clip = 5.0f;
  RndBonus rnd(2, c, Rng(8));
  // first dimension mean 3, std 2; second mean -1, std 0.5
  Rng data(9);
  std::vector<float> x;
  for (int i = 0; i < 20000; ++i) {
    x.push_back(3.0f + 2.0f * data.normal());
    x.push_back(-1.0f + 0.5f * data.normal());
  }
  rnd.observe(x.data(), 20000);
  EXPECT_NEAR(rnd.obs_stats().mean()[0], 3.0, 0.05);
  EXPECT_NEAR(rnd.obs_stats().stddev(1), 0.5, 0.01);

  const float probe[6] = {3.0f, -1.0f, 1000.0f, -1000.0f, 5.0f, -0.5f};
  float out[6];
  rnd.normalize(probe, 3, out);
  EXPECT_NEAR(out[0], 0.0f, 0.05f);
  EXPECT_NEAR(out[1], 0.0f, 0.05f);
  EXPECT_EQ(out[2], 5.0f) << "far above the mean clips to +obs_clip";
  EXPECT_EQ(out[3], -5.0f) << "far below clips to -obs_clip";
  const double z0 = (5.0 - rnd.obs_stats().mean()[0]) / (rnd.obs_stats().stddev(0) + 1e-8);
  const double z1 = (-0.5 - rnd.obs_stats().mean()[1]) / (rnd.obs_stats().stddev(1) + 1e-8);
  EXPECT_NEAR(out[4], z0, 1e-5);
  EXPECT_NEAR(out[5], z1, 1e-5);

  // a clipped input reads the same as any other beyond the clip: identical errors
  const float far_a[2] = {1e3f, -1e3f}, far_b[2] = {1e6f, -1e6f};
  float ea = 0, eb = 0;
  rnd.error(far_a, 1, &ea);
  rnd.error(far_b, 1, &eb);
  EXPECT_EQ(ea, eb);
}

TEST(RndBonus, ObservationSizeIsChecked) {
  RndBonus rnd(3, small_config(), Rng(1));
  const std::vector<float> two(2, 0.0f);
  EXPECT_THROW(rnd.observe(two), std::invalid_argument);
  RndConfig bad = small_config();
  bad.output = 0;
  EXPECT_THROW(RndBonus(3, bad, Rng(1)), std::invalid_argument);
}

TEST(RndBonus, SaveLoadIsBitIdentical) {
  RndBonus a(3, small_config(), Rng(10));
  RndBonus b(3, small_config(), Rng(11));  // another seed: load must overwrite everything
  Rng data(12);
  const auto x = normal_rows(data, 16, 3);
  a.observe(x.data(), 16);
  for (int i = 0; i < 4; ++i) a.train(x.data(), 16);
  ArchiveWriter w;
  a.save(w);
  b.load(ArchiveReader::parse(w.serialize()));
  for (int i = 0; i < 4; ++i) {
    a.observe(x.data() + 3 * i, 1);
    b.observe(x.data() + 3 * i, 1);
    EXPECT_EQ(a.train(x.data(), 16), b.train(x.data(), 16));
  }
  std::vector<float> ea(16), eb(16);
  a.error(x.data(), 16, ea.data());
  b.error(x.data(), 16, eb.data());
  EXPECT_EQ(ea, eb);
}

TEST(RndBonus, LoadRejectsAnotherShape) {
  RndBonus a(3, small_config(), Rng(1));
  RndConfig wider = small_config();
  wider.hidden = 65;
  RndBonus b(3, wider, Rng(1));
  ArchiveWriter w;
  a.save(w);
  EXPECT_THROW(b.load(ArchiveReader::from(w)), ArchiveError);
}

// ---- the intrinsic-return scale ----

TEST(IntrinsicReturnScale, DividesByTheRunningStdOfDiscountedReturns) {
  IntrinsicReturnScale scale(1, 0.5);
  EXPECT_EQ(scale.scale(), 1.0) << "1 until two returns are known";
  // returns: 1, 0.5 + 2 = 2.5, 1.25 + 4 = 5.25, then the episode ends and it restarts: 3
  const double rewards[4] = {1, 2, 4, 3};
  const bool ends[4] = {false, false, true, false};
  const double returns[4] = {1, 2.5, 5.25, 3};
  for (int i = 0; i < 4; ++i) scale.add(0, rewards[i], ends[i]);
  double mean = 0, var = 0;
  for (double r : returns) mean += r / 4;
  for (double r : returns) var += (r - mean) * (r - mean) / 4;
  EXPECT_NEAR(scale.stddev(), std::sqrt(var), 1e-6);
  EXPECT_NEAR(scale.scale(), std::sqrt(var) + 1e-8, 1e-6);
  EXPECT_EQ(scale.current_return(0), 3.0);
  EXPECT_EQ(scale.count(), 4.0);
}

TEST(IntrinsicReturnScale, ActorsAccumulateSeparatelyAndResetAtEpisodeEnd) {
  IntrinsicReturnScale scale(2, 0.9);
  scale.add(0, 1.0, false);
  scale.add(1, 10.0, false);
  scale.add(0, 1.0, false);
  EXPECT_NEAR(scale.current_return(0), 1.9, 1e-12);
  EXPECT_EQ(scale.current_return(1), 10.0);
  scale.add(1, 1.0, true);
  EXPECT_EQ(scale.current_return(1), 0.0);
  EXPECT_THROW(IntrinsicReturnScale(0, 0.9), std::invalid_argument);
  EXPECT_THROW(IntrinsicReturnScale(1, 1.5), std::invalid_argument);
}

// ---- the explorer ----

// One transition into the stream and the explorer.
void feed(RndExplorer& ex, ReplayBuffer& stream, const std::vector<float>& obs, const std::vector<float>& action,
          float reward, const std::vector<float>& next_obs, bool terminated, bool truncated = false) {
  stream.add(obs, action, reward, next_obs, terminated);
  ex.observe(0, TransitionView{obs, action, reward, next_obs, terminated, truncated});
}

TEST(RndExplorer, RefusesADiscreteObservationSpaceByName) {
  // RND's networks read floats: the explorer says so, with the space it was given
  FixedLearner learner({0.0f});
  ExplorerContext ctx = make_context(Space::box(1, -1.0f, 1.0f), &learner);
  ctx.spec.observation = Space::discrete(6);
  try {
    RndExplorer ex(small_explorer_config(), ctx);
    FAIL() << "a Discrete observation space was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "rnd-v1: expected a Box observation space, got Discrete(6)");
  }
}

TEST(RndExplorer, BatchRewardIsExtrinsicPlusBetaTimesScaledError) {
  FixedLearner learner({0.0f});
  RndExplorer ex(small_explorer_config(), make_context(Space::box(1, -1.0f, 1.0f), &learner));
  ReplayBuffer stream(200, 3, 1);
  ReplayBuffer* streams[1] = {&stream};
  Rng data(3);
  for (int i = 0; i < 60; ++i) {
    const auto o = normal_rows(data, 1, 3), n = normal_rows(data, 1, 3);
    feed(ex, stream, o, {0.0f}, o[0], n, false, i % 20 == 19);  // extrinsic reward = obs[0]
    if (i == 0) ex.update(streams);  // the return statistics start with the predictor's first step
  }
  ASSERT_GT(ex.return_scale().count(), 2.0);
  const double scale = ex.return_scale().scale();
  EXPECT_NE(scale, 1.0);

  Batch batch(16, 3, 1);
  ex.make_batch(streams, batch);
  std::vector<float> errors(16);
  RndBonus copy = ex.rnd();  // error() needs a mutable module; a copy leaves the explorer alone
  copy.error(batch.next_obs_data(), 16, errors.data());
  for (std::size_t r = 0; r < 16; ++r) {
    const float extrinsic = batch.obs(r)[0];
    const float expected = extrinsic + static_cast<float>(0.5 * errors[r] / scale);
    EXPECT_NEAR(batch.reward()[r], expected, 1e-4f * std::max(1.0f, std::abs(expected))) << "row " << r;
    EXPECT_GT(batch.reward()[r], extrinsic) << "the bonus is positive";
  }
  Metrics m;
  ex.report(m);
  double bonus_mean = -1;
  for (const auto& [k, v] : m.values())
    if (k == "bonus_mean") bonus_mean = v;
  EXPECT_GT(bonus_mean, 0.0);
}

TEST(RndExplorer, ObserveFeedsTheNormaliserAndTheIntrinsicReturn) {
  FixedLearner learner({0.0f});
  RndExplorer ex(small_explorer_config(), make_context(Space::box(1, -1.0f, 1.0f), &learner));
  ReplayBuffer stream(10, 3, 1);
  ReplayBuffer* streams[1] = {&stream};
  const std::vector<float> o = {0, 0, 0}, n = {1, 2, 3};
  feed(ex, stream, o, {0.0f}, 0.0f, n, false);
  EXPECT_EQ(ex.rnd().obs_stats().count(), 1.0);
  EXPECT_EQ(ex.rnd().obs_stats().mean()[2], 3.0) << "the normaliser sees the next observation";
  EXPECT_EQ(ex.return_scale().count(), 0.0) << "before the predictor trains, only the normaliser learns";
  EXPECT_EQ(ex.return_scale().current_return(0), 0.0);

  ex.update(streams);
  feed(ex, stream, n, {0.0f}, 0.0f, o, false);
  EXPECT_EQ(ex.rnd().obs_stats().count(), 2.0);
  EXPECT_EQ(ex.return_scale().count(), 1.0);
  const double first = ex.return_scale().current_return(0);
  EXPECT_GT(first, 0.0);
  feed(ex, stream, o, {0.0f}, 0.0f, n, false);
  float error = 0;
  RndBonus copy = ex.rnd();
  copy.error(n.data(), 1, &error);
  EXPECT_NEAR(ex.return_scale().current_return(0), 0.99 * first + error, 1e-6) << "R <- gamma R + e(s')";
  feed(ex, stream, n, {0.0f}, 0.0f, o, true);
  EXPECT_EQ(ex.return_scale().current_return(0), 0.0) << "the intrinsic return restarts with each episode";
}

TEST(RndExplorer, NoBonusBeforeThePredictorTrains) {
  FixedLearner learner({0.0f});
  RndExplorer ex(small_explorer_config(), make_context(Space::box(1, -1.0f, 1.0f), &learner));
  ReplayBuffer stream(100, 3, 1);
  ReplayBuffer* streams[1] = {&stream};
  Rng data(9);
  for (int i = 0; i < 30; ++i) {
    const auto o = normal_rows(data, 1, 3), n = normal_rows(data, 1, 3);
    feed(ex, stream, o, {0.0f}, o[0], n, false);
  }
  Batch batch(16, 3, 1);
  ex.make_batch(streams, batch);
  for (std::size_t r = 0; r < 16; ++r) EXPECT_EQ(batch.reward()[r], batch.obs(r)[0]) << "row " << r;
  ex.update(streams);
  for (int i = 0; i < 3; ++i) {
    const auto o = normal_rows(data, 1, 3), n = normal_rows(data, 1, 3);
    feed(ex, stream, o, {0.0f}, o[0], n, false);
  }
  ex.make_batch(streams, batch);
  for (std::size_t r = 0; r < 16; ++r) EXPECT_GT(batch.reward()[r], batch.obs(r)[0]) << "row " << r;
}

TEST(RndExplorer, UpdateTrainsThePredictorTowardsTheSeenObservations) {
  FixedLearner learner({0.0f});
  RndExplorer::Config c = small_explorer_config();
  RndExplorer ex(c, make_context(Space::box(1, -1.0f, 1.0f), &learner));
  ReplayBuffer stream(100, 3, 1);
  const std::vector<float> o = {0.1f, 0.2f, 0.3f}, seen = {0.5f, -0.5f, 1.0f};
  Rng data(4);
  for (int i = 0; i < 50; ++i) ex.observe(0, TransitionView{o, std::vector<float>{0}, 0, normal_rows(data, 1, 3), false, false});
  feed(ex, stream, o, {0.0f}, 0.0f, seen, false);
  ReplayBuffer* streams[1] = {&stream};
  // the raw error, read through a copy of the module so the explorer is left alone
  auto error_of = [&](const std::vector<float>& x) {
    RndBonus copy = ex.rnd();
    float e = 0;
    copy.error(x.data(), 1, &e);
    return e;
  };
  const float before[1] = {error_of(seen)};
  for (int i = 0; i < 200; ++i) ex.update(streams);
  const float after[1] = {error_of(seen)};
  EXPECT_LT(after[0], 0.05f * before[0]);
  Metrics m;
  ex.report(m);
  bool has_loss = false;
  for (const auto& [k, v] : m.values()) has_loss |= k == "predictor_loss" && v > 0;
  EXPECT_TRUE(has_loss);
}

TEST(RndExplorer, DiscreteActionsAreEpsilonGreedy) {
  FixedLearner learner({2.0f});
  RndExplorer::Config c = small_explorer_config();
  c.noise.epsilon = 0.0;
  c.noise.epsilon_final = 0.0;
  RndExplorer greedy(c, make_context(Space::discrete(4), &learner));
  std::vector<float> a(1);
  const std::vector<float> o = {0, 0, 0};
  for (int i = 0; i < 50; ++i) {
    greedy.act(0, o, a);
    ASSERT_EQ(a[0], 2.0f);
  }
  EXPECT_EQ(learner.calls, 50);

  c.noise.epsilon = 1.0;
  c.noise.epsilon_final = 1.0;
  RndExplorer random(c, make_context(Space::discrete(4), &learner));
  int counts[4] = {0, 0, 0, 0};
  for (int i = 0; i < 4000; ++i) {
    random.act(0, o, a);
    ++counts[static_cast<int>(a[0])];
  }
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(counts[k], 1000, 120);
  EXPECT_EQ(learner.calls, 50) << "a random action does not ask the learner";
  EXPECT_THROW(random.act(1, o, a), std::out_of_range);
}

TEST(RndExplorer, GaussianNoiseHasSigmaTimesHalfRange) {
  FixedLearner learner({0.5f});
  RndExplorer::Config c = small_explorer_config();
  c.noise.sigma = 0.1;
  RndExplorer ex(c, make_context(Space::box(1, -2.0f, 2.0f), &learner));
  std::vector<float> a(1);
  const std::vector<float> o = {0, 0, 0};
  double sum = 0, sq = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    ex.act(0, o, a);
    sum += a[0];
    sq += (a[0] - 0.5) * (a[0] - 0.5);
  }
  EXPECT_NEAR(sum / n, 0.5, 0.01);
  EXPECT_NEAR(std::sqrt(sq / n), 0.2, 0.01);
}

// Drives an explorer through a fixed scripted run; returns everything it produced.
std::vector<float> drive(RndExplorer& ex, ReplayBuffer& stream, Rng data, int steps) {
  std::vector<float> trace;
  std::vector<float> action(1);
  Batch batch(16, 3, 1);
  ReplayBuffer* streams[1] = {&stream};
  for (int i = 0; i < steps; ++i) {
    const auto o = normal_rows(data, 1, 3), n = normal_rows(data, 1, 3);
    ex.act(0, o, action);
    trace.push_back(action[0]);
    feed(ex, stream, o, action, 0.0f, n, false, i % 7 == 6);
    ex.make_batch(streams, batch);
    trace.insert(trace.end(), batch.reward().begin(), batch.reward().end());
    ex.update(streams);
  }
  Metrics m;
  ex.report(m);
  for (const auto& [k, v] : m.values()) trace.push_back(static_cast<float>(v));
  return trace;
}

TEST(RndExplorer, SaveLoadResumesBitIdentically) {
  FixedLearner la({0.1f}), lb({0.1f});
  RndExplorer a(small_explorer_config(), make_context(Space::box(1, -1.0f, 1.0f), &la, 3));
  RndExplorer b(small_explorer_config(), make_context(Space::box(1, -1.0f, 1.0f), &lb, 99));
  ReplayBuffer sa(100, 3, 1), sb(100, 3, 1);
  drive(a, sa, Rng(5), 12);

  ArchiveWriter wa, ws;
  a.save(wa);
  sa.save(ws);
  b.load(ArchiveReader::parse(wa.serialize()));
  sb.load(ArchiveReader::from(ws));
  EXPECT_EQ(drive(a, sa, Rng(6), 10), drive(b, sb, Rng(6), 10));
}

TEST(RndExplorer, LoadRejectsAnotherNoiseMode) {
  FixedLearner learner({0.0f});
  RndExplorer box(small_explorer_config(), make_context(Space::box(1, -1.0f, 1.0f), &learner));
  RndExplorer disc(small_explorer_config(), make_context(Space::discrete(3), &learner));
  ArchiveWriter w;
  box.save(w);
  EXPECT_THROW(disc.load(ArchiveReader::from(w)), ArchiveError);
}

// ---- hot path ----

#ifdef RND_COUNT_ALLOCS
TEST(RndExplorer, WarmStepsDoNotAllocate) {
  FixedLearner learner({0.2f});
  auto c = small_explorer_config();
  RndExplorer ex(c, make_context(Space::box(1, -1.0f, 1.0f), &learner));
  ReplayBuffer stream(100, 3, 1);
  ReplayBuffer* streams[1] = {&stream};
  Batch batch(16, 3, 1);
  std::vector<float> obs(3), next(3), action(1);
  Rng data(8);
  // one step of the trainer: act, store, observe, batch, update
  auto step = [&](int i) {
    for (float& v : obs) v = data.normal();
    for (float& v : next) v = data.normal();
    ex.act(0, obs, action);
    stream.add(obs, action, 0.0f, next, i % 9 == 8);
    ex.observe(0, TransitionView{obs, action, 0.0f, next, i % 9 == 8, i % 13 == 12});
    ex.make_batch(streams, batch);
    ex.update(streams);
  };
  for (int i = 0; i < 40; ++i) step(i);
  g_allocs = 0;
  g_counting = true;
  for (int i = 40; i < 60; ++i) step(i);
  g_counting = false;
  EXPECT_EQ(g_allocs.load(), 0);
}
#endif

// ---- registration ----

TEST(RndPlugin, RegistersTheExplorerWithDocumentedParameters) {
  const PluginDescriptor* d = xplore_plugin_descriptor();
  ASSERT_NE(d, nullptr);
  EXPECT_STREQ(d->plugin_name, "rnd");
  const auto& entries = d->components()->entries();
  ASSERT_EQ(entries.size(), 1u);
  EXPECT_EQ(entries[0].id, "rnd-v1");
  EXPECT_EQ(entries[0].kind, ComponentKind::explorer);
  for (const char* key : {"beta", "gamma_intrinsic", "hidden", "layers", "output", "lr", "obs_clip", "batch_size",
                          "noise", "sigma", "epsilon", "epsilon_final", "decay_start", "decay_steps", "random_steps"}) {
    const ParamSpec* spec = entries[0].schema.find(key);
    ASSERT_NE(spec, nullptr) << key;
    EXPECT_FALSE(spec->doc.empty()) << key;
  }

  // the factory builds an explorer from the defaults (the paper's sizes)
  FixedLearner learner({0.0f});
  const Params p = apply_schema(entries[0].schema, Params{});
  const auto c = RndExplorer::config_from(p);
  EXPECT_EQ(c.rnd.hidden, 256);
  EXPECT_EQ(c.rnd.output, 512);
  EXPECT_FLOAT_EQ(c.rnd.lr, 1e-4f);
  EXPECT_FLOAT_EQ(c.rnd.obs_clip, 5.0f);
  auto ex = entries[0].make_explorer(p, make_context(Space::box(1, -1.0f, 1.0f), &learner));
  EXPECT_EQ(ex->num_actors(), 1);
}

}  // namespace
}  // namespace xplore::rnd
