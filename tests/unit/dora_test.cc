// SPDX-License-Identifier: MIT
// Unit tests of the dora-v1 explorer: E starts near 1 and falls where visited, the bonus
// formula and shaping, SARSA pairing and targets, save/load, noise and registration.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "explorers/dora/dora_explorer.h"
#include "xplore/plugin.h"
#include "xplore/replay.h"

extern "C" const xplore::PluginDescriptor* xplore_plugin_descriptor();

// ---- allocation counting (glibc: the executable's malloc wins over libc's) ------------

#include "support/count_allocations.h"
#ifdef XPLORE_COUNT_ALLOCS
#define DORA_COUNT_ALLOCS 1
#endif

namespace xplore::dora {
namespace {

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

ExplorerContext make_context(Space action, Learner* learner, std::uint64_t seed = 7) {
  ExplorerContext ctx;
  ctx.spec.observation = Space::box(3, -10.0f, 10.0f);
  ctx.spec.action = std::move(action);
  ctx.spec.max_episode_steps = 100;
  ctx.learner = learner;
  ctx.rng = Rng(seed);
  ctx.batch_size = 16;
  return ctx;
}

// a small, fast-learning E network; the defaults are checked in the registration test
DoraExplorer::Config small_config() {
  DoraExplorer::Config c;
  c.hidden = 32;
  c.layers = 2;
  c.lr = 1e-3;
  c.memory = 1000;
  return c;
}

std::vector<float> normal_row(Rng& rng, std::size_t dim = 3) {
  std::vector<float> x(dim);
  for (float& v : x) v = rng.normal();
  return x;
}

// Background transitions that end by truncation: they feed the observation normaliser
// but, having no next action in their episode, never reach the SARSA memory.
void feed_background(DoraExplorer& ex, Rng& rng, int count, const std::vector<float>& action) {
  for (int i = 0; i < count; ++i) {
    const auto o = normal_row(rng), n = normal_row(rng);
    ex.observe(0, TransitionView{o, action, 0.0f, n, false, true});
  }
}

double e_of(DoraExplorer& ex, const std::vector<float>& obs, const std::vector<float>& action) {
  float e = 0;
  ex.e_values(obs.data(), action.data(), 1, &e);
  return e;
}

double bonus_of(DoraExplorer& ex, const std::vector<float>& obs, const std::vector<float>& action) {
  float b = 0;
  ex.bonus(obs.data(), action.data(), 1, &b);
  return b;
}

// ---- E-values ----

TEST(DoraExplorer, RefusesADiscreteObservationSpaceByName) {
  // DORA's E-network reads floats: the explorer says so, with the space it was given
  FixedLearner learner({0.0f});
  ExplorerContext ctx = make_context(Space::box(1, -1.0f, 1.0f), &learner);
  ctx.spec.observation = Space::discrete(6);
  try {
    DoraExplorer ex(small_config(), ctx);
    FAIL() << "a Discrete observation space was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "dora-v1: expected a Box observation space, got Discrete(6)");
  }
}

TEST(DoraEValues, StartNearOne) {
  FixedLearner learner({0.0f});
  DoraExplorer::Config c;  // default sizes, e_init 0.99
  DoraExplorer ex(c, make_context(Space::box(1, -1.0f, 1.0f), &learner));
  Rng rng(1);
  feed_background(ex, rng, 50, {0.0f});
  for (int i = 0; i < 100; ++i) {
    const auto o = normal_row(rng);
    const std::vector<float> a = {rng.uniform(-1.0f, 1.0f)};
    const double e = e_of(ex, o, a);
    ASSERT_GT(e, 0.98) << "E must start near 1";
    ASSERT_LT(e, 1.0);
    const double b = bonus_of(ex, o, a);
    EXPECT_NEAR(b, 0.05 / std::sqrt(-std::log(e) + 0.01), 1e-5);
    EXPECT_GT(b, 0.3) << "a never-visited pair has a high bonus";
  }
}

TEST(DoraEValues, RepeatedlyVisitedPairFallsWhileANovelOneStaysHigh) {
  FixedLearner learner({0.0f});
  DoraExplorer ex(small_config(), make_context(Space::box(1, -1.0f, 1.0f), &learner));
  Rng rng(2);
  feed_background(ex, rng, 200, {0.0f});
  const std::vector<float> s = {0.5f, -0.5f, 0.2f}, a = {0.3f}, s_next = {0.6f, -0.4f, 0.1f};
  const std::vector<float> novel_s = {-2.5f, 2.5f, -2.0f}, novel_a = {-0.9f};

  const double e_before = e_of(ex, s, a), bonus_before = bonus_of(ex, s, a);
  const double novel_before = e_of(ex, novel_s, novel_a);
  // the visited pair: an episode of one step that truly ends, again and again
  ReplayBuffer* no_streams[1] = {nullptr};
  for (int i = 0; i < 300; ++i) {
    ex.observe(0, TransitionView{s, a, 0.0f, s_next, true, false});
    ex.update(no_streams);
  }
  const double e_after = e_of(ex, s, a), bonus_after = bonus_of(ex, s, a);
  const double novel_after = e_of(ex, novel_s, novel_a);

  EXPECT_LT(e_after, 0.2) << "E of a visited pair falls (from " << e_before << ")";
  EXPECT_LT(bonus_after, 0.5 * bonus_before) << "and its bonus with it";
  EXPECT_GT(novel_after, 0.5 * novel_before) << "a far-away pair keeps most of its E";
  EXPECT_GT(bonus_of(ex, novel_s, novel_a), 2.0 * bonus_after);
  EXPECT_EQ(ex.train_steps(), 300u);
}

TEST(DoraEValues, NonTerminalLoopDecaysThroughGammaE) {
  FixedLearner learner({0.0f});
  DoraExplorer::Config c = small_config();
  c.gamma_e = 0.5;
  c.tau = 1.0;  // bootstrap from E itself: E(s, a) -> 0.5 E(s, a) -> ... -> 0
  DoraExplorer ex(c, make_context(Space::box(1, -1.0f, 1.0f), &learner));
  Rng rng(3);
  feed_background(ex, rng, 200, {0.0f});
  const std::vector<float> s = {0.2f, 0.1f, -0.3f}, a = {0.5f};
  ReplayBuffer* no_streams[1] = {nullptr};
  // s -> s with the same action, never ending: every tuple is (s, a, s, a, not terminal)
  for (int i = 0; i < 300; ++i) {
    ex.observe(0, TransitionView{s, a, 0.0f, s, false, false});
    ex.update(no_streams);
  }
  EXPECT_LT(e_of(ex, s, a), 0.3);
}

TEST(DoraEValues, DiscreteActionsAreOneHotAndCountedApart) {
  FixedLearner learner({0.0f});
  DoraExplorer ex(small_config(), make_context(Space::discrete(3), &learner));
  Rng rng(4);
  feed_background(ex, rng, 200, {0.0f});
  const std::vector<float> s = {0.3f, 0.3f, 0.3f}, n = {0.0f, 0.0f, 0.0f};
  ReplayBuffer* no_streams[1] = {nullptr};
  for (int i = 0; i < 300; ++i) {
    ex.observe(0, TransitionView{s, std::vector<float>{1.0f}, 0.0f, n, true, false});
    ex.update(no_streams);
  }
  const double e0 = e_of(ex, s, {0.0f}), e1 = e_of(ex, s, {1.0f}), e2 = e_of(ex, s, {2.0f});
  EXPECT_LT(e1, 0.2);
  EXPECT_GT(e0, 2.0 * e1) << "the untaken actions in the same state stay less visited";
  EXPECT_GT(e2, 2.0 * e1);
}

// ---- bonus ----

TEST(DoraBonus, FormulaIsBetaOverSqrtOfMinusLogEPlusAHundredth) {
  for (double z : {-8.0, -1.0, 0.0, 0.5, 2.0, 4.6, 9.0}) {
    const double e = 1.0 / (1.0 + std::exp(-z));
    EXPECT_NEAR(DoraExplorer::bonus_from_logit(z, 0.05), 0.05 / std::sqrt(-std::log(e) + 0.01), 1e-9) << z;
  }
  EXPECT_NEAR(DoraExplorer::bonus_from_logit(60.0, 0.05), 0.05 / 0.1, 1e-9) << "E = 1: beta / sqrt(0.01)";
  const double tiny = DoraExplorer::bonus_from_logit(-200.0, 0.05);
  EXPECT_TRUE(std::isfinite(tiny));
  EXPECT_GT(tiny, 0.0);
  EXPECT_LT(tiny, 0.01);
  EXPECT_NEAR(DoraExplorer::bonus_from_logit(1.0, 2.0), 40.0 * DoraExplorer::bonus_from_logit(1.0, 0.05), 1e-9);
}

TEST(DoraBonus, MakeBatchAddsTheBonusOfEachRowsPair) {
  FixedLearner learner({0.0f});
  DoraExplorer ex(small_config(), make_context(Space::box(1, -1.0f, 1.0f), &learner));
  Rng rng(5);
  ReplayBuffer stream(100, 3, 1);
  for (int i = 0; i < 40; ++i) {
    const auto o = normal_row(rng), n = normal_row(rng);
    const std::vector<float> a = {rng.uniform(-1.0f, 1.0f)};
    stream.add(o, a, o[0], n, false);  // extrinsic reward = obs[0], readable from the row
    ex.observe(0, TransitionView{o, a, o[0], n, false, i % 10 == 9});
  }
  ReplayBuffer* streams[1] = {&stream};
  for (int i = 0; i < 20; ++i) ex.update(streams);

  Batch batch(16, 3, 1);
  ex.make_batch(streams, batch);
  std::vector<float> bonus(16);
  ex.bonus(batch.obs_data(), batch.action_data(), 16, bonus.data());
  for (std::size_t r = 0; r < 16; ++r) {
    EXPECT_FLOAT_EQ(batch.reward()[r], batch.obs(r)[0] + bonus[r]) << "row " << r;
    EXPECT_GT(bonus[r], 0.0f);
  }
  Metrics m;
  ex.report(m);
  double bonus_mean = -1, e_mean = -1;
  for (const auto& [k, v] : m.values()) {
    if (k == "bonus_mean") bonus_mean = v;
    if (k == "e_mean") e_mean = v;
  }
  EXPECT_GT(bonus_mean, 0.0);
  EXPECT_GT(e_mean, 0.0);
  EXPECT_LT(e_mean, 1.0);
}

// ---- SARSA pairing and targets ----

TEST(DoraSarsa, ConsecutiveTransitionsPairWithTheNextActionTaken) {
  FixedLearner learner({0.0f});
  DoraExplorer ex(small_config(), make_context(Space::box(1, -1.0f, 1.0f), &learner));
  auto obs = [](float k) { return std::vector<float>{k, k, k}; };
  auto act = [](float k) { return std::vector<float>{k / 10.0f}; };
  auto tell = [&](float k, bool terminated, bool truncated) {
    ex.observe(0, TransitionView{obs(k), act(k), 0.0f, obs(k + 1), terminated, truncated});
  };
  tell(1, false, false);  // waits for its next action
  EXPECT_EQ(ex.memory().size(), 0u);
  tell(2, false, false);  // pairs 1 with a2
  tell(3, true, false);   // pairs 2 with a3; 3 is terminal and goes in at once
  tell(5, false, true);   // truncated: no next action in its episode, left out
  tell(7, false, false);
  EXPECT_EQ(ex.memory().size(), 3u);
  tell(8, false, false);  // pairs 7 with a8
  ASSERT_EQ(ex.memory().size(), 4u);

  const float expected[4][4] = {{1, 1, 2, 0}, {2, 2, 3, 0}, {3, 3, 0, 1}, {7, 7, 8, 0}};  // s, a, a', terminal
  for (std::size_t i = 0; i < 4; ++i) {
    float o[3], a[1], n[3], a2[1], term;
    ex.memory().get(i, o, a, n, a2, &term);
    EXPECT_EQ(o[0], expected[i][0]) << i;
    EXPECT_FLOAT_EQ(a[0], expected[i][1] / 10.0f) << i;
    EXPECT_EQ(n[0], expected[i][0] + 1) << i;
    EXPECT_FLOAT_EQ(a2[0], expected[i][2] / 10.0f) << i;
    EXPECT_EQ(term, expected[i][3]) << i;
  }
}

TEST(DoraSarsa, MemoryIsARingOfItsCapacity) {
  FixedLearner learner({0.0f});
  DoraExplorer::Config c = small_config();
  c.memory = 3;
  DoraExplorer ex(c, make_context(Space::box(1, -1.0f, 1.0f), &learner));
  for (int k = 0; k < 5; ++k) {
    const std::vector<float> o(3, static_cast<float>(k)), a = {0.0f};
    ex.observe(0, TransitionView{o, a, 0.0f, o, true, false});
  }
  ASSERT_EQ(ex.memory().size(), 3u);
  float o[3], a[1], n[3], a2[1], term;
  ex.memory().get(0, o, a, n, a2, &term);
  EXPECT_EQ(o[0], 3.0f) << "the 4th tuple overwrote the oldest";
  ex.memory().get(1, o, a, n, a2, &term);
  EXPECT_EQ(o[0], 4.0f);
  ex.memory().get(2, o, a, n, a2, &term);
  EXPECT_EQ(o[0], 2.0f);
}

// The mean target of the E steps since the last report.
double target_mean(DoraExplorer& ex) {
  Metrics m;
  ex.report(m);
  for (const auto& [k, v] : m.values())
    if (k == "e_target_mean") return v;
  return -1;
}

TEST(DoraSarsa, TerminalTargetsAreZeroOthersGammaTimesNextE) {
  FixedLearner learner({0.0f});
  DoraExplorer::Config c = small_config();
  c.gamma_e = 0.9;
  ReplayBuffer* no_streams[1] = {nullptr};
  Rng rng(6);
  const std::vector<float> s = {0.1f, 0.2f, 0.3f}, a = {0.4f};

  DoraExplorer terminal(c, make_context(Space::box(1, -1.0f, 1.0f), &learner));
  terminal.observe(0, TransitionView{s, a, 0.0f, s, true, false});
  terminal.update(no_streams);
  EXPECT_EQ(target_mean(terminal), 0.0);

  DoraExplorer ongoing(c, make_context(Space::box(1, -1.0f, 1.0f), &learner));
  feed_background(ongoing, rng, 50, a);
  const std::vector<float> s2 = {-0.3f, 0.0f, 0.3f}, a2 = {-0.2f};
  ongoing.observe(0, TransitionView{s, a, 0.0f, s2, false, false});
  ongoing.observe(0, TransitionView{s2, a2, 0.0f, s, false, true});
  ASSERT_EQ(ongoing.memory().size(), 1u);
  const double next_e = e_of(ongoing, s2, a2);  // the target network starts as a copy
  ongoing.update(no_streams);
  EXPECT_NEAR(target_mean(ongoing), 0.9 * next_e, 1e-6);

  // with no tuple yet, update trains nothing
  DoraExplorer empty(c, make_context(Space::box(1, -1.0f, 1.0f), &learner));
  empty.update(no_streams);
  EXPECT_EQ(empty.train_steps(), 0u);
}

// ---- noise ----

TEST(DoraNoise, DiscreteEpsilonGreedyAndGaussianBox) {
  FixedLearner learner({2.0f});
  DoraExplorer::Config c = small_config();
  c.noise.epsilon = 0.0;
  c.noise.epsilon_final = 0.0;
  DoraExplorer greedy(c, make_context(Space::discrete(4), &learner));
  std::vector<float> a(1);
  const std::vector<float> o = {0, 0, 0};
  for (int i = 0; i < 20; ++i) {
    greedy.act(0, o, a);
    ASSERT_EQ(a[0], 2.0f);
  }
  EXPECT_THROW(greedy.act(1, o, a), std::out_of_range);

  FixedLearner centre({0.0f});
  DoraExplorer noisy(small_config(), make_context(Space::box(1, -1.0f, 1.0f), &centre));
  double sq = 0;
  for (int i = 0; i < 20000; ++i) {
    noisy.act(0, o, a);
    sq += a[0] * a[0];
  }
  EXPECT_NEAR(std::sqrt(sq / 20000), 0.1, 0.005);
}

// ---- save and load ----

// Drives an explorer through a scripted run; returns everything it produced.
std::vector<float> drive(DoraExplorer& ex, ReplayBuffer& stream, Rng data, int steps) {
  std::vector<float> trace;
  std::vector<float> action(1);
  Batch batch(16, 3, 1);
  ReplayBuffer* streams[1] = {&stream};
  for (int i = 0; i < steps; ++i) {
    const auto o = normal_row(data), n = normal_row(data);
    ex.act(0, o, action);
    trace.push_back(action[0]);
    stream.add(o, action, 0.0f, n, i % 5 == 4);
    ex.observe(0, TransitionView{o, action, 0.0f, n, i % 5 == 4, i % 7 == 6});
    ex.make_batch(streams, batch);
    trace.insert(trace.end(), batch.reward().begin(), batch.reward().end());
    ex.update(streams);
  }
  Metrics m;
  ex.report(m);
  for (const auto& [k, v] : m.values()) trace.push_back(static_cast<float>(v));
  return trace;
}

TEST(DoraState, SaveLoadResumesBitIdentically) {
  FixedLearner la({0.1f}), lb({0.1f});
  DoraExplorer a(small_config(), make_context(Space::box(1, -1.0f, 1.0f), &la, 3));
  DoraExplorer b(small_config(), make_context(Space::box(1, -1.0f, 1.0f), &lb, 99));
  ReplayBuffer sa(100, 3, 1), sb(100, 3, 1);
  drive(a, sa, Rng(5), 12);  // ends mid-episode: a transition is waiting for its next action

  ArchiveWriter wa, ws;
  a.save(wa);
  sa.save(ws);
  b.load(ArchiveReader::parse(wa.serialize()));
  sb.load(ArchiveReader::from(ws));
  EXPECT_EQ(b.memory().size(), a.memory().size());
  EXPECT_EQ(drive(a, sa, Rng(6), 10), drive(b, sb, Rng(6), 10));
}

TEST(DoraState, LoadRejectsAnotherActionKindOrMemory) {
  FixedLearner learner({0.0f});
  DoraExplorer box(small_config(), make_context(Space::box(1, -1.0f, 1.0f), &learner));
  DoraExplorer disc(small_config(), make_context(Space::discrete(3), &learner));
  ArchiveWriter w;
  box.save(w);
  EXPECT_THROW(disc.load(ArchiveReader::from(w)), ArchiveError);
  DoraExplorer::Config bigger = small_config();
  bigger.memory = 2000;
  DoraExplorer other(bigger, make_context(Space::box(1, -1.0f, 1.0f), &learner));
  EXPECT_THROW(other.load(ArchiveReader::from(w)), ArchiveError);
}

// ---- hot path ----

#ifdef DORA_COUNT_ALLOCS
TEST(DoraState, WarmStepsDoNotAllocate) {
  FixedLearner learner({0.2f});
  auto c = small_config();
  c.memory = 20;  // full after 20 steps; a full ring never grows
  DoraExplorer ex(c, make_context(Space::box(1, -1.0f, 1.0f), &learner));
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

TEST(DoraPlugin, RegistersTheExplorerWithDocumentedParameters) {
  const PluginDescriptor* d = xplore_plugin_descriptor();
  ASSERT_NE(d, nullptr);
  EXPECT_STREQ(d->plugin_name, "dora");
  const auto& entries = d->components()->entries();
  ASSERT_EQ(entries.size(), 1u);
  EXPECT_EQ(entries[0].id, "dora-v1");
  EXPECT_EQ(entries[0].kind, ComponentKind::explorer);
  for (const char* key : {"beta", "gamma_e", "hidden", "layers", "lr", "tau", "e_init", "normalize_obs", "obs_clip",
                          "memory", "batch_size", "noise", "sigma", "epsilon", "epsilon_final", "decay_start",
                          "decay_steps", "random_steps"}) {
    const ParamSpec* spec = entries[0].schema.find(key);
    ASSERT_NE(spec, nullptr) << key;
    EXPECT_FALSE(spec->doc.empty()) << key;
  }
  FixedLearner learner({0.0f});
  const Params p = apply_schema(entries[0].schema, Params{});
  const auto c = DoraExplorer::config_from(p);
  EXPECT_DOUBLE_EQ(c.beta, 0.05);
  EXPECT_DOUBLE_EQ(c.gamma_e, 0.99);
  auto ex = entries[0].make_explorer(p, make_context(Space::discrete(3), &learner));
  EXPECT_EQ(ex->num_actors(), 1);
}

}  // namespace
}  // namespace xplore::dora
