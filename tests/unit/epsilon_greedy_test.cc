// SPDX-License-Identifier: MIT
// Unit tests of epsilon_greedy-v1: the decay schedule, the noise, sampling, save/load, registration.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "explorers/epsilon_greedy/epsilon_greedy.h"
#include "xplore/plugin.h"
#include "xplore/replay.h"

extern "C" const xplore::PluginDescriptor* xplore_plugin_descriptor();

namespace xplore::epsilon_greedy {
namespace {

// A learner whose greedy action is a fixed vector; counts how often it was asked.
class FixedLearner : public Learner {
 public:
  explicit FixedLearner(std::vector<float> greedy) : greedy_(std::move(greedy)) {}
  void act(std::span<const float>, ActMode mode, std::span<float> action) override {
    ++calls;
    last_mode = mode;
    for (std::size_t i = 0; i < action.size(); ++i) action[i] = greedy_[i];
  }
  void update(const Batch&) override {}
  void td_error(const Batch& b, std::span<float> out) override {
    for (std::size_t i = 0; i < b.size(); ++i) out[i] = 0.0f;
  }
  void save(ArchiveWriter&) const override {}
  void load(const ArchiveReader&) override {}
  int calls = 0;
  ActMode last_mode = ActMode::behaviour;

 private:
  std::vector<float> greedy_;
};

ExplorerContext make_context(Space action, Learner* learner, std::uint64_t seed = 7) {
  ExplorerContext ctx;
  ctx.spec.observation = Space::box(2, -1.0f, 1.0f);
  ctx.spec.action = std::move(action);
  ctx.spec.max_episode_steps = 100;
  ctx.learner = learner;
  ctx.rng = Rng(seed);
  ctx.batch_size = 8;
  return ctx;
}

EpsilonGreedy::Config discrete_config(double eps, double final_eps, std::uint64_t decay) {
  EpsilonGreedy::Config c;
  c.epsilon = eps;
  c.epsilon_final = final_eps;
  c.decay_steps = decay;
  return c;
}

const std::vector<float> kObs = {0.0f, 0.0f};

// ---- schedule ----

TEST(EpsilonGreedySchedule, LinearDecayValues) {
  FixedLearner learner({0.0f});
  EpsilonGreedy ex(discrete_config(1.0, 0.01, 100), make_context(Space::discrete(4), &learner));
  EXPECT_DOUBLE_EQ(ex.epsilon_at(0), 1.0);
  EXPECT_DOUBLE_EQ(ex.epsilon_at(50), 0.505);
  EXPECT_DOUBLE_EQ(ex.epsilon_at(25), 1.0 - 0.99 * 0.25);
  EXPECT_DOUBLE_EQ(ex.epsilon_at(100), 0.01);
  EXPECT_DOUBLE_EQ(ex.epsilon_at(100000), 0.01);
}

TEST(EpsilonGreedySchedule, DecayStartHoldsThenDecays) {
  FixedLearner learner({0.0f});
  EpsilonGreedy::Config c = discrete_config(1.0, 0.1, 200);
  c.decay_start = 1000;
  EpsilonGreedy ex(c, make_context(Space::discrete(4), &learner));
  EXPECT_DOUBLE_EQ(ex.epsilon_at(999), 1.0);
  EXPECT_DOUBLE_EQ(ex.epsilon_at(1000), 1.0);
  EXPECT_DOUBLE_EQ(ex.epsilon_at(1100), 0.55);
  EXPECT_DOUBLE_EQ(ex.epsilon_at(1200), 0.1);
}

TEST(EpsilonGreedySchedule, ZeroDecayStepsJumpsToFinal) {
  FixedLearner learner({0.0f});
  EpsilonGreedy ex(discrete_config(0.5, 0.05, 0), make_context(Space::discrete(2), &learner));
  EXPECT_DOUBLE_EQ(ex.epsilon_at(0), 0.05);
}

TEST(EpsilonGreedySchedule, ActAdvancesTheSchedule) {
  FixedLearner learner({0.0f});
  EpsilonGreedy ex(discrete_config(1.0, 0.0, 10), make_context(Space::discrete(3), &learner));
  std::vector<float> a(1);
  for (int i = 0; i < 4; ++i) ex.act(0, kObs, a);
  EXPECT_EQ(ex.steps(), 4u);
  EXPECT_DOUBLE_EQ(ex.current_epsilon(), 0.6);
  Metrics m;
  ex.report(m);
  ASSERT_FALSE(m.values().empty());
  EXPECT_EQ(m.values()[0].first, "epsilon");
  EXPECT_DOUBLE_EQ(m.values()[0].second, 0.6);
}

TEST(EpsilonGreedySchedule, FinalAboveStartIsAParamError) {
  Params given;
  given.set("epsilon", 0.1);
  given.set("epsilon_final", 0.5);
  try {
    EpsilonGreedy::config_from(apply_schema(EpsilonGreedy::schema(), given));
    FAIL() << "epsilon_final > epsilon was accepted";
  } catch (const ParamError& e) {
    EXPECT_EQ(e.key(), "epsilon_final");
  }
  const auto defaults = EpsilonGreedy::config_from(apply_schema(EpsilonGreedy::schema(), Params{}));
  EXPECT_EQ(defaults.noise, Noise::gaussian);
  EXPECT_DOUBLE_EQ(defaults.sigma, 0.1);
  EXPECT_DOUBLE_EQ(defaults.epsilon, 1.0);
  EXPECT_DOUBLE_EQ(defaults.epsilon_final, 0.01);
}

// ---- discrete actions ----

TEST(EpsilonGreedyDiscrete, RandomActionRateMatchesEpsilon) {
  FixedLearner learner({0.0f});
  EpsilonGreedy ex(discrete_config(0.2, 0.2, 0), make_context(Space::discrete(4), &learner));
  std::vector<float> a(1);
  const int n = 40000;
  int not_greedy = 0;
  std::set<float> seen;
  for (int i = 0; i < n; ++i) {
    ex.act(0, kObs, a);
    ASSERT_TRUE(a[0] == 0.0f || a[0] == 1.0f || a[0] == 2.0f || a[0] == 3.0f) << a[0];
    seen.insert(a[0]);
    not_greedy += a[0] != 0.0f;
  }
  // a random action differs from the greedy one 3 times in 4
  EXPECT_NEAR(static_cast<double>(not_greedy) / n, 0.2 * 0.75, 0.01);
  EXPECT_EQ(seen.size(), 4u);
  EXPECT_EQ(learner.last_mode, ActMode::greedy);
  EXPECT_NEAR(static_cast<double>(learner.calls) / n, 0.8, 0.01);
}

TEST(EpsilonGreedyDiscrete, EpsilonZeroIsGreedyAndOneIsUniform) {
  FixedLearner learner({2.0f});
  EpsilonGreedy greedy(discrete_config(0.0, 0.0, 0), make_context(Space::discrete(3), &learner));
  std::vector<float> a(1);
  for (int i = 0; i < 500; ++i) {
    greedy.act(0, kObs, a);
    ASSERT_EQ(a[0], 2.0f);
  }
  FixedLearner unused({2.0f});
  EpsilonGreedy random(discrete_config(1.0, 1.0, 0), make_context(Space::discrete(3), &unused));
  int counts[3] = {0, 0, 0};
  for (int i = 0; i < 30000; ++i) {
    random.act(0, kObs, a);
    ++counts[static_cast<int>(a[0])];
  }
  EXPECT_EQ(unused.calls, 0);
  for (int c : counts) EXPECT_NEAR(c / 30000.0, 1.0 / 3.0, 0.015);
}

TEST(EpsilonGreedyDiscrete, RandomStepsComeFirst) {
  FixedLearner learner({0.0f});
  EpsilonGreedy::Config c = discrete_config(0.0, 0.0, 0);
  c.random_steps = 50;
  EpsilonGreedy ex(c, make_context(Space::discrete(5), &learner));
  std::vector<float> a(1);
  for (int i = 0; i < 50; ++i) ex.act(0, kObs, a);
  EXPECT_EQ(learner.calls, 0);
  ex.act(0, kObs, a);
  EXPECT_EQ(learner.calls, 1);
}

TEST(EpsilonGreedyDiscrete, OnlyActorZero) {
  FixedLearner learner({0.0f});
  EpsilonGreedy ex(discrete_config(1.0, 0.01, 10), make_context(Space::discrete(2), &learner));
  std::vector<float> a(1);
  EXPECT_EQ(ex.num_actors(), 1);
  EXPECT_THROW(ex.act(1, kObs, a), std::out_of_range);
}

// ---- continuous actions ----

TEST(EpsilonGreedyContinuous, GaussianNoiseHasSigmaTimesHalfRange) {
  FixedLearner learner({0.5f, -0.25f});
  EpsilonGreedy::Config c;
  c.sigma = 0.1;
  // a [-2, 2] box in the first dimension, [0, 1] in the second
  EpsilonGreedy ex(c, make_context(Space::box({-2.0f, -1.0f}, {2.0f, 1.0f}), &learner));
  std::vector<float> a(2);
  const int n = 40000;
  double sum0 = 0, sq0 = 0, sum1 = 0, sq1 = 0;
  for (int i = 0; i < n; ++i) {
    ex.act(0, kObs, a);
    sum0 += a[0];
    sq0 += (a[0] - 0.5) * (a[0] - 0.5);
    sum1 += a[1];
    sq1 += (a[1] + 0.25) * (a[1] + 0.25);
  }
  EXPECT_NEAR(sum0 / n, 0.5, 0.005);
  EXPECT_NEAR(std::sqrt(sq0 / n), 0.2, 0.005);  // 0.1 x half range 2
  EXPECT_NEAR(sum1 / n, -0.25, 0.003);
  EXPECT_NEAR(std::sqrt(sq1 / n), 0.1, 0.003);  // 0.1 x half range 1
  EXPECT_EQ(learner.calls, n);
  Metrics m;
  ex.report(m);
  EXPECT_EQ(m.values()[0].first, "sigma");
}

TEST(EpsilonGreedyContinuous, GaussianNoiseIsClippedToTheBox) {
  FixedLearner learner({0.95f});
  EpsilonGreedy::Config c;
  c.sigma = 1.0;
  EpsilonGreedy ex(c, make_context(Space::box(1, -1.0f, 1.0f), &learner));
  std::vector<float> a(1);
  int at_bound = 0;
  for (int i = 0; i < 2000; ++i) {
    ex.act(0, kObs, a);
    ASSERT_GE(a[0], -1.0f);
    ASSERT_LE(a[0], 1.0f);
    at_bound += a[0] == 1.0f;
  }
  EXPECT_GT(at_bound, 500);  // about half the draws land above the bound
}

TEST(EpsilonGreedyContinuous, UniformModeDrawsInsideTheBox) {
  FixedLearner learner({0.0f});
  EpsilonGreedy::Config c;
  c.noise = Noise::uniform;
  c.epsilon = 1.0;
  c.epsilon_final = 1.0;
  EpsilonGreedy ex(c, make_context(Space::box(1, 1.0f, 3.0f), &learner));
  ASSERT_TRUE(ex.uses_epsilon());
  std::vector<float> a(1);
  double sum = 0;
  for (int i = 0; i < 20000; ++i) {
    ex.act(0, kObs, a);
    ASSERT_GE(a[0], 1.0f);
    ASSERT_LT(a[0], 3.0f);
    sum += a[0];
  }
  EXPECT_NEAR(sum / 20000, 2.0, 0.02);
  EXPECT_EQ(learner.calls, 0);
}

TEST(EpsilonGreedyContinuous, UniformModeClipsTheGreedyAction) {
  FixedLearner learner({5.0f});
  EpsilonGreedy::Config c;
  c.noise = Noise::uniform;
  c.epsilon = 0.0;
  c.epsilon_final = 0.0;
  EpsilonGreedy ex(c, make_context(Space::box(1, -1.0f, 1.0f), &learner));
  std::vector<float> a(1);
  ex.act(0, kObs, a);
  EXPECT_EQ(a[0], 1.0f);
  EXPECT_EQ(learner.calls, 1);
}

// ---- batches, save and load ----

TEST(EpsilonGreedyState, MakeBatchSamplesStreamZero) {
  FixedLearner learner({0.0f});
  EpsilonGreedy ex(discrete_config(1.0, 0.01, 10), make_context(Space::discrete(2), &learner));
  ReplayBuffer stream(100, 2, 1);
  for (int i = 0; i < 10; ++i) {
    const float o[2] = {static_cast<float>(i), 0.0f};
    const float act[1] = {static_cast<float>(i % 2)};
    stream.add(o, act, static_cast<float>(i), o, false);
  }
  Batch batch(64, 2, 1);
  ReplayBuffer* streams[1] = {&stream};
  ex.make_batch(streams, batch);
  std::set<float> rewards;
  for (std::size_t r = 0; r < batch.size(); ++r) {
    rewards.insert(batch.reward()[r]);
    ASSERT_EQ(batch.obs(r)[0], batch.reward()[r]);  // rows stay whole transitions
  }
  EXPECT_GT(rewards.size(), 5u);
  EXPECT_LE(*rewards.rbegin(), 9.0f);
}

TEST(EpsilonGreedyState, SaveLoadResumesIdentically) {
  FixedLearner la({0.3f}), lb({0.3f});
  EpsilonGreedy::Config c;
  c.noise = Noise::uniform;
  c.epsilon = 1.0;
  c.epsilon_final = 0.1;
  c.decay_steps = 100;
  EpsilonGreedy a(c, make_context(Space::box(1, -1.0f, 1.0f), &la, 3));
  EpsilonGreedy b(c, make_context(Space::box(1, -1.0f, 1.0f), &lb, 99));  // another seed: load must overwrite it
  std::vector<float> xa(1), xb(1);
  ReplayBuffer stream(50, 2, 1);
  for (int i = 0; i < 37; ++i) {
    a.act(0, kObs, xa);
    stream.add(kObs, xa, static_cast<float>(i), kObs, false);
  }
  Batch ba(16, 2, 1), bb(16, 2, 1);
  ReplayBuffer* streams[1] = {&stream};
  a.make_batch(streams, ba);

  ArchiveWriter w;
  a.save(w);
  b.load(ArchiveReader::from(w));
  EXPECT_EQ(b.steps(), 37u);
  EXPECT_DOUBLE_EQ(b.current_epsilon(), a.current_epsilon());
  for (int i = 0; i < 60; ++i) {
    a.act(0, kObs, xa);
    b.act(0, kObs, xb);
    ASSERT_EQ(xa, xb) << "step " << i;
  }
  a.make_batch(streams, ba);
  b.make_batch(streams, bb);
  for (std::size_t r = 0; r < ba.size(); ++r) ASSERT_EQ(ba.reward()[r], bb.reward()[r]);
  Metrics ma, mb;
  a.report(ma);
  b.report(mb);
  EXPECT_EQ(ma.values(), mb.values());
}

TEST(EpsilonGreedyState, LoadRejectsAnotherMode) {
  FixedLearner learner({0.0f});
  EpsilonGreedy discrete(discrete_config(1.0, 0.01, 10), make_context(Space::discrete(2), &learner));
  EpsilonGreedy continuous(EpsilonGreedy::Config{}, make_context(Space::box(1, -1.0f, 1.0f), &learner));
  ArchiveWriter w;
  discrete.save(w);
  EXPECT_THROW(continuous.load(ArchiveReader::from(w)), ArchiveError);
}

TEST(EpsilonGreedyState, SameSeedSameActions) {
  FixedLearner la({0.0f}), lb({0.0f});
  EpsilonGreedy a(EpsilonGreedy::Config{}, make_context(Space::box(1, -1.0f, 1.0f), &la, 5));
  EpsilonGreedy b(EpsilonGreedy::Config{}, make_context(Space::box(1, -1.0f, 1.0f), &lb, 5));
  EpsilonGreedy c(EpsilonGreedy::Config{}, make_context(Space::box(1, -1.0f, 1.0f), &lb, 6));
  std::vector<float> xa(1), xb(1), xc(1);
  bool differs = false;
  for (int i = 0; i < 20; ++i) {
    a.act(0, kObs, xa);
    b.act(0, kObs, xb);
    c.act(0, kObs, xc);
    ASSERT_EQ(xa, xb);
    differs |= xa != xc;
  }
  EXPECT_TRUE(differs);
}

// ---- registration ----

TEST(EpsilonGreedyPlugin, RegistersTheExplorer) {
  const PluginDescriptor* d = xplore_plugin_descriptor();
  ASSERT_NE(d, nullptr);
  EXPECT_STREQ(d->plugin_name, "epsilon_greedy");
  const auto& entries = d->components()->entries();
  ASSERT_EQ(entries.size(), 1u);
  EXPECT_EQ(entries[0].id, "epsilon_greedy-v1");
  EXPECT_EQ(entries[0].kind, ComponentKind::explorer);
  FixedLearner learner({0.0f});
  auto ex = entries[0].make_explorer(apply_schema(entries[0].schema, Params{}),
                                     make_context(Space::discrete(2), &learner));
  ASSERT_NE(ex, nullptr);
  EXPECT_EQ(ex->num_actors(), 1);
}

}  // namespace
}  // namespace xplore::epsilon_greedy
