// SPDX-License-Identifier: MIT
// Unit tests of qxplore-v1: actors, batch mixing, r_x, Qx's training, the ablations,
// save/load, allocation and registration, over fake learners (no concrete learner type).
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "explorers/qxplore/config.h"
#include "explorers/qxplore/mixing.h"
#include "explorers/qxplore/qxplore.h"
#include "xplore/plugin.h"
#include "xplore/replay.h"

extern "C" const xplore::PluginDescriptor* xplore_plugin_descriptor();

#include "support/count_allocations.h"
#ifdef XPLORE_COUNT_ALLOCS
#define QXPLORE_COUNT_ALLOCS 1
#endif

namespace xplore::qxplore {
namespace {

// ---- fakes --------------------------------------------------------------------------

// A learner with a fixed greedy action and a TD error that is a known function of the
// batch and of how many updates it has taken: delta = r - 2 obs[0] + 0.01 updates.
class FakeLearner : public Learner {
 public:
  explicit FakeLearner(std::vector<float> greedy) : greedy_(std::move(greedy)) {
    last_update_rewards.reserve(1024);
  }
  void act(std::span<const float>, ActMode mode, std::span<float> action) override {
    ++act_calls;
    last_mode = mode;
    for (std::size_t i = 0; i < action.size(); ++i) action[i] = greedy_[i];
  }
  void update(const Batch& b) override {
    ++updates;
    last_update_rewards.assign(b.reward().begin(), b.reward().end());
  }
  void td_error(const Batch& b, std::span<float> out) override {
    ++td_calls;
    updates_at_td = updates;
    for (std::size_t i = 0; i < b.size(); ++i) out[i] = delta_of(b.reward()[i], b.obs(i)[0], updates);
  }
  void report(Metrics& out) override { out.add("loss", 1.5); }
  void save(ArchiveWriter& out) const override { out.put_u64("updates", updates); }
  void load(const ArchiveReader& in) override { updates = in.get_u64("updates"); }

  static float delta_of(float r, float obs0, std::uint64_t updates) {
    return r - 2.0f * obs0 + 0.01f * static_cast<float>(updates);
  }

  int act_calls = 0, td_calls = 0;
  std::uint64_t updates = 0, updates_at_td = 0;
  ActMode last_mode = ActMode::behaviour;
  std::vector<float> last_update_rewards;

 private:
  std::vector<float> greedy_;
};

// What a test needs around the explorer: the primary learner, the Qx the context made,
// and the arguments the explorer passed to make_learner.
struct Rig {
  EnvSpec spec;
  std::unique_ptr<FakeLearner> learner;
  std::shared_ptr<FakeLearner> qx;
  int made = 0;
  std::string made_name;
  Params made_overrides;
  std::unique_ptr<QXplore> explorer;
};

EnvSpec box_spec() {
  EnvSpec s;
  s.observation = Space::box(2, -1.0f, 1.0f);
  s.action = Space::box({-2.0f, -1.0f}, {2.0f, 1.0f});
  s.max_episode_steps = 50;
  return s;
}

EnvSpec discrete_spec() {
  EnvSpec s;
  s.observation = Space::box(2, -1.0f, 1.0f);
  s.action = Space::discrete(4);
  s.max_episode_steps = 50;
  return s;
}

// The Config of the schema's defaults with some values replaced.
Config config_with(std::vector<std::pair<std::string, ParamValue>> values = {}) {
  Params given;
  for (auto& [k, v] : values) given.set(k, v);
  return config_from_params(apply_schema(make_schema(), given));
}

std::unique_ptr<Rig> make_rig(const Config& config, EnvSpec spec = box_spec(), std::uint64_t seed = 7,
                              std::size_t batch_size = 8) {
  auto rig = std::make_unique<Rig>();
  rig->spec = spec;
  const bool discrete = spec.action.is_discrete();
  rig->learner = std::make_unique<FakeLearner>(discrete ? std::vector<float>{1.0f} : std::vector<float>{0.5f, -0.25f});
  ExplorerContext ctx;
  ctx.spec = spec;
  ctx.learner = rig->learner.get();
  ctx.rng = Rng(seed).derive("explorer");
  ctx.batch_size = batch_size;
  Rig* raw = rig.get();
  ctx.make_learner = [raw, discrete](const Params& overrides, const std::string& name) -> std::shared_ptr<Learner> {
    ++raw->made;
    raw->made_name = name;
    raw->made_overrides = overrides;
    raw->qx = std::make_shared<FakeLearner>(discrete ? std::vector<float>{3.0f} : std::vector<float>{-1.5f, 0.75f});
    return raw->qx;
  };
  rig->explorer = std::make_unique<QXplore>(config, ctx);
  return rig;
}

// Two streams whose transitions say where they came from: obs[0] is 0 in stream 0 and
// 1 in stream 1, and rewards are distinct per row.
struct Streams {
  std::vector<std::unique_ptr<ReplayBuffer>> owned;
  std::vector<ReplayBuffer*> views;
  Streams(const EnvSpec& spec, int count, int rows) {
    for (int s = 0; s < count; ++s) {
      owned.push_back(std::make_unique<ReplayBuffer>(1000, spec.observation.dim(), spec.action.dim()));
      views.push_back(owned.back().get());
      for (int r = 0; r < rows; ++r) {
        const std::vector<float> obs{static_cast<float>(s), 0.01f * static_cast<float>(r)};
        std::vector<float> action(spec.action.dim(), 0.0f);
        const float reward = 0.1f * static_cast<float>(r) - 0.3f * static_cast<float>(s);
        owned.back()->add(obs, action, reward, obs, r % 7 == 0);
      }
    }
  }
};

int rows_from_stream(const Batch& b, int stream) {
  int n = 0;
  for (std::size_t i = 0; i < b.size(); ++i) n += b.obs(i)[0] == static_cast<float>(stream) ? 1 : 0;
  return n;
}

// ---- structure ----------------------------------------------------------------------

TEST(QXploreStructure, TwoActorsAndQxMadeThroughTheContext) {
  Params qx_overrides;
  qx_overrides.set("lr", 1e-4);
  Config c = config_with();
  c.qx = qx_overrides;
  auto rig = make_rig(c);
  EXPECT_EQ(rig->explorer->num_actors(), 2);
  EXPECT_EQ(rig->made, 1);
  EXPECT_EQ(rig->made_name, "qxplore/qx");
  ASSERT_TRUE(rig->made_overrides.has("lr"));
  EXPECT_DOUBLE_EQ(rig->made_overrides.get_real("lr"), 1e-4);
  EXPECT_EQ(rig->explorer->qx(), rig->qx.get());
  EXPECT_EQ(rig->explorer->eval_policies(), std::vector<std::string>{"qx"});
}

TEST(QXploreStructure, ActorZeroActsWithQAndActorOneWithQx) {
  auto rig = make_rig(config_with({{"sigma", 0.0}}));
  const std::vector<float> obs{0.1f, 0.2f};
  std::vector<float> a(2);
  rig->explorer->act(0, obs, a);
  EXPECT_EQ(a, (std::vector<float>{0.5f, -0.25f}));
  EXPECT_EQ(rig->learner->last_mode, ActMode::greedy);
  rig->explorer->act(1, obs, a);
  EXPECT_EQ(a, (std::vector<float>{-1.5f, 0.75f}));
  EXPECT_EQ(rig->learner->act_calls, 1);
  EXPECT_EQ(rig->qx->act_calls, 1);
  EXPECT_THROW(rig->explorer->act(2, obs, a), std::out_of_range);
  std::vector<float> wrong(3);
  EXPECT_THROW(rig->explorer->act(0, obs, wrong), std::invalid_argument);
}

TEST(QXploreStructure, EvalActIsQxGreedyWithoutNoise) {
  auto rig = make_rig(config_with({{"sigma", 1.0}}));
  const std::vector<float> obs{0.1f, 0.2f};
  std::vector<float> a(2);
  for (int k = 0; k < 5; ++k) {
    rig->explorer->eval_act(0, obs, a);
    EXPECT_EQ(a, (std::vector<float>{-1.5f, 0.75f}));
  }
  EXPECT_THROW(rig->explorer->eval_act(1, obs, a), std::out_of_range);
}

TEST(QXploreStructure, MissingLearnerOrFactoryIsAClearError) {
  ExplorerContext ctx;
  ctx.spec = box_spec();
  ctx.batch_size = 4;
  EXPECT_THROW(QXplore(config_with(), ctx), std::invalid_argument);
  FakeLearner learner({0.0f, 0.0f});
  ctx.learner = &learner;
  try {
    QXplore ex(config_with(), ctx);
    FAIL() << "expected an error without make_learner";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("Qx"), std::string::npos) << e.what();
  }
  // a single policy needs no second learner
  EXPECT_NO_THROW(QXplore(config_with({{"single_policy", true}}), ctx));
}

// ---- noise --------------------------------------------------------------------------

TEST(QXploreNoise, GaussianNoiseHasSigmaTimesHalfRangeAndStaysInTheBox) {
  auto rig = make_rig(config_with({{"sigma", 0.1}}));
  const std::vector<float> obs{0.0f, 0.0f};
  std::vector<float> a(2);
  double sum0 = 0, sq0 = 0;
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    rig->explorer->act(0, obs, a);
    ASSERT_TRUE(rig->spec.action.contains(a));
    sum0 += a[0] - 0.5;
    sq0 += (a[0] - 0.5) * (a[0] - 0.5);
  }
  const double mean = sum0 / n, std = std::sqrt(sq0 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 0.01);
  EXPECT_NEAR(std, 0.1 * 2.0, 0.01);  // half range of [-2, 2] is 2
}

TEST(QXploreNoise, ActorsDrawFromTheirOwnStreams) {
  // actor 1's actions do not depend on how often actor 0 acted
  auto a = make_rig(config_with());
  auto b = make_rig(config_with());
  const std::vector<float> obs{0.0f, 0.0f};
  std::vector<float> x(2), y(2);
  for (int k = 0; k < 10; ++k) a->explorer->act(0, obs, x);
  for (int k = 0; k < 5; ++k) {
    a->explorer->act(1, obs, x);
    b->explorer->act(1, obs, y);
    EXPECT_EQ(x, y);
  }
}

TEST(QXploreNoise, DiscreteUsesTheEpsilonSchedule) {
  auto greedy = make_rig(config_with({{"epsilon", 0.0}, {"epsilon_final", 0.0}}), discrete_spec());
  const std::vector<float> obs{0.0f, 0.0f};
  std::vector<float> a(1);
  for (int k = 0; k < 50; ++k) {
    greedy->explorer->act(0, obs, a);
    EXPECT_EQ(a[0], 1.0f);
    greedy->explorer->act(1, obs, a);
    EXPECT_EQ(a[0], 3.0f);
  }
  auto random = make_rig(config_with({{"epsilon", 1.0}, {"epsilon_final", 1.0}}), discrete_spec());
  std::set<float> seen;
  for (int k = 0; k < 200; ++k) {
    random->explorer->act(1, obs, a);
    ASSERT_TRUE(random->spec.action.contains(a));
    seen.insert(a[0]);
  }
  EXPECT_EQ(seen.size(), 4u);
  EXPECT_EQ(random->qx->act_calls, 0) << "a random action needs no greedy one";
  // the linear decay, per actor
  auto decaying = make_rig(config_with({{"epsilon", 1.0}, {"epsilon_final", 0.1}, {"decay_steps", std::int64_t{100}}}),
                           discrete_spec());
  EXPECT_DOUBLE_EQ(decaying->explorer->noise(0).epsilon_at(50), 0.55);
  for (int k = 0; k < 100; ++k) decaying->explorer->act(0, obs, a);
  EXPECT_EQ(decaying->explorer->noise(0).steps(), 100u);
  EXPECT_EQ(decaying->explorer->noise(1).steps(), 0u);
}

// ---- batches and r_x ----------------------------------------------------------------

TEST(QXploreBatches, OwnRowsRoundTheRatio) {
  EXPECT_EQ(own_rows(0.75, 128), 96u);
  EXPECT_EQ(own_rows(0.75, 10), 8u);  // 7.5 rounds up
  EXPECT_EQ(own_rows(0.0, 10), 0u);
  EXPECT_EQ(own_rows(1.0, 10), 10u);
  EXPECT_EQ(own_rows(0.5, 1), 1u);
}

TEST(QXploreBatches, QAndQxBatchesAreMixedByTheirRatios) {
  for (double ratio_q : {0.0, 0.25, 0.75, 1.0}) {
    for (double ratio_qx : {0.0, 0.5, 0.75}) {
      auto rig = make_rig(config_with({{"ratio_q", ratio_q}, {"ratio_qx", ratio_qx}}));
      Streams s(rig->spec, 2, 50);
      Batch batch(40, 2, 2);
      rig->explorer->make_batch(s.views, batch);
      EXPECT_EQ(rows_from_stream(batch, 0), static_cast<int>(own_rows(ratio_q, 40))) << ratio_q;
      EXPECT_EQ(rows_from_stream(batch, 1), 40 - static_cast<int>(own_rows(ratio_q, 40)));
      const Batch& qx = rig->explorer->qx_batch();
      ASSERT_EQ(qx.size(), 40u);
      EXPECT_EQ(rows_from_stream(qx, 1), static_cast<int>(own_rows(ratio_qx, 40))) << ratio_qx;
      EXPECT_EQ(rows_from_stream(qx, 0), 40 - static_cast<int>(own_rows(ratio_qx, 40)));
    }
  }
}

TEST(QXploreBatches, QBatchKeepsExtrinsicRewards) {
  auto rig = make_rig(config_with());
  Streams s(rig->spec, 2, 50);
  Batch batch(32, 2, 2);
  rig->explorer->make_batch(s.views, batch);
  for (std::size_t i = 0; i < batch.size(); ++i) {
    const float stream = batch.obs(i)[0];
    const float row = std::round(batch.obs(i)[1] / 0.01f);
    EXPECT_FLOAT_EQ(batch.reward()[i], 0.1f * row - 0.3f * stream);
  }
}

TEST(QXploreBatches, RxIsTheAbsoluteTdErrorOfThePrimaryLearnerBeforeItsUpdate) {
  auto rig = make_rig(config_with({{"rx_scale", 2.0}}));
  Streams s(rig->spec, 2, 50);
  Batch batch(32, 2, 2);
  for (int it = 0; it < 3; ++it) {
    const std::uint64_t before = rig->learner->updates;
    rig->explorer->make_batch(s.views, batch);
    EXPECT_EQ(rig->learner->updates_at_td, before) << "r_x must come from Q before Q's update";
    EXPECT_EQ(rig->qx->td_calls, 0) << "r_x is the primary learner's TD error, not Qx's";
    const Batch& qx = rig->explorer->qx_batch();
    const auto rx = rig->explorer->last_rx();
    for (std::size_t i = 0; i < qx.size(); ++i) {
      const float stream = qx.obs(i)[0];
      const float row = std::round(qx.obs(i)[1] / 0.01f);
      const float r = 0.1f * row - 0.3f * stream;
      const float expected = std::fabs(FakeLearner::delta_of(r, stream, before));
      EXPECT_FLOAT_EQ(rx[i], expected);
      EXPECT_FLOAT_EQ(qx.reward()[i], 2.0f * expected);
    }
    rig->learner->update(batch);
    rig->explorer->update(s.views);
    // Qx trained on its own batch, whose rewards are r_x
    EXPECT_EQ(rig->qx->updates, static_cast<std::uint64_t>(it + 1));
    ASSERT_EQ(rig->qx->last_update_rewards.size(), qx.size());
    for (std::size_t i = 0; i < qx.size(); ++i) EXPECT_EQ(rig->qx->last_update_rewards[i], qx.reward()[i]);
  }
  EXPECT_EQ(rig->explorer->qx_updates(), 3u);
}

TEST(QXploreBatches, SignedAblationUsesMinusDelta) {
  auto rig = make_rig(config_with({{"reward", std::string("td_signed")}}));
  Streams s(rig->spec, 2, 50);
  Batch batch(32, 2, 2);
  rig->explorer->make_batch(s.views, batch);
  const Batch& qx = rig->explorer->qx_batch();
  bool some_negative = false;
  for (std::size_t i = 0; i < qx.size(); ++i) {
    const float stream = qx.obs(i)[0];
    const float r = 0.1f * std::round(qx.obs(i)[1] / 0.01f) - 0.3f * stream;
    EXPECT_FLOAT_EQ(qx.reward()[i], -FakeLearner::delta_of(r, stream, 0));
    some_negative |= qx.reward()[i] < 0;
  }
  EXPECT_TRUE(some_negative);
}

TEST(QXploreBatches, UpdateWithoutABatchDoesNothing) {
  auto rig = make_rig(config_with());
  Streams s(rig->spec, 2, 5);
  rig->explorer->update(s.views);
  EXPECT_EQ(rig->qx->updates, 0u);
  Batch batch(8, 2, 2);
  rig->explorer->make_batch(s.views, batch);
  rig->explorer->update(s.views);
  rig->explorer->update(s.views);  // one batch, one Qx update
  EXPECT_EQ(rig->qx->updates, 1u);
}

TEST(QXploreBatches, TooFewStreamsIsAnError) {
  auto rig = make_rig(config_with());
  Streams s(rig->spec, 1, 5);
  Batch batch(8, 2, 2);
  EXPECT_THROW(rig->explorer->make_batch(s.views, batch), std::invalid_argument);
}

// ---- ablations ----------------------------------------------------------------------

TEST(QXploreAblations, RewardPredictionErrorShrinksAsThePredictorLearns) {
  auto rig = make_rig(config_with({{"reward", std::string("reward_prediction")}, {"aux_lr", 3e-3}}));
  // both streams give reward 0.4 everywhere: the predictor can learn it exactly
  EnvSpec spec = rig->spec;
  std::vector<std::unique_ptr<ReplayBuffer>> owned;
  std::vector<ReplayBuffer*> views;
  Rng data(3);
  for (int s = 0; s < 2; ++s) {
    owned.push_back(std::make_unique<ReplayBuffer>(100, 2, 2));
    views.push_back(owned.back().get());
    for (int r = 0; r < 50; ++r) {
      const std::vector<float> obs{data.uniform(-1, 1), data.uniform(-1, 1)};
      const std::vector<float> act{data.uniform(-2, 2), data.uniform(-1, 1)};
      owned.back()->add(obs, act, 0.4f, obs, false);
    }
  }
  Batch batch(32, 2, 2);
  auto mean_rx = [&] {
    double m = 0;
    for (float x : rig->explorer->last_rx()) m += x;
    return m / 32.0;
  };
  rig->explorer->make_batch(views, batch);
  const double first = mean_rx();
  for (int k = 0; k < 300; ++k) rig->explorer->make_batch(views, batch);
  const double last = mean_rx();
  EXPECT_EQ(rig->learner->td_calls, 0) << "the predictor replaces Q in r_x";
  for (float x : rig->explorer->last_rx()) EXPECT_GE(x, 0.0f);
  EXPECT_LT(last, 0.2 * first) << "first " << first << " last " << last;
  Metrics m;
  rig->explorer->report(m);
  bool has_loss = false;
  for (const auto& [k, v] : m.values()) has_loss |= k == "predictor_loss";
  EXPECT_TRUE(has_loss);
}

TEST(QXploreAblations, RewardPredictionTakesDiscreteActions) {
  auto rig = make_rig(config_with({{"reward", std::string("reward_prediction")}}), discrete_spec());
  Streams s(rig->spec, 2, 20);
  Batch batch(16, 2, 1);
  rig->explorer->make_batch(s.views, batch);
  for (float x : rig->explorer->last_rx()) EXPECT_TRUE(std::isfinite(x));
}

TEST(QXploreAblations, SinglePolicyHasOneActorAndShapesTheLearnersBatch) {
  auto rig = make_rig(config_with({{"single_policy", true}, {"rx_scale", 0.5}}));
  EXPECT_EQ(rig->explorer->num_actors(), 1);
  EXPECT_EQ(rig->made, 0) << "no Qx with a single policy";
  EXPECT_EQ(rig->explorer->qx(), nullptr);
  EXPECT_TRUE(rig->explorer->eval_policies().empty());
  const std::vector<float> obs{0.0f, 0.0f};
  std::vector<float> a(2);
  EXPECT_THROW(rig->explorer->act(1, obs, a), std::out_of_range);

  Streams s(rig->spec, 1, 50);
  Batch batch(32, 2, 2);
  rig->explorer->make_batch(s.views, batch);
  EXPECT_EQ(rig->learner->td_calls, 0) << "r_x comes from V(s), not from the learner";
  const auto rx = rig->explorer->last_rx();
  for (std::size_t i = 0; i < batch.size(); ++i) {
    const float r = 0.1f * std::round(batch.obs(i)[1] / 0.01f);
    EXPECT_GE(rx[i], 0.0f);
    EXPECT_NEAR(batch.reward()[i], r + 0.5f * rx[i], 1e-5f);
  }
}

TEST(QXploreAblations, SinglePolicyValueLearnsSoItsTdErrorFalls) {
  auto rig = make_rig(config_with({{"single_policy", true}, {"aux_lr", 3e-3}}));
  // terminal transitions with reward 1: V(s) -> 1 and delta_V -> 0
  ReplayBuffer stream(100, 2, 2);
  Rng data(5);
  for (int r = 0; r < 50; ++r) {
    const std::vector<float> obs{data.uniform(-1, 1), data.uniform(-1, 1)};
    stream.add(obs, std::vector<float>{0.0f, 0.0f}, 1.0f, obs, true);
  }
  std::vector<ReplayBuffer*> views{&stream};
  Batch batch(32, 2, 2);
  auto mean_rx = [&] {
    double m = 0;
    for (float x : rig->explorer->last_rx()) m += x;
    return m / 32.0;
  };
  rig->explorer->make_batch(views, batch);
  const double first = mean_rx();
  for (int k = 0; k < 400; ++k) rig->explorer->make_batch(views, batch);
  EXPECT_LT(mean_rx(), 0.1 * first);
}

TEST(QXploreAblations, RndErrorIsNoveltyOfTheNextObservationAndFallsWithTraining) {
  auto rig = make_rig(config_with({{"reward", std::string("rnd")},
                                   {"rnd_hidden", std::int64_t{32}},
                                   {"rnd_output", std::int64_t{16}},
                                   {"rnd_lr", 1e-3}}));
  Streams s(rig->spec, 2, 50);
  // the normaliser sees every actor's next observations
  for (int a = 0; a < 2; ++a)
    for (int r = 0; r < 50; ++r) {
      const std::vector<float> o{static_cast<float>(a), 0.01f * static_cast<float>(r)}, act{0.0f, 0.0f};
      rig->explorer->observe(a, TransitionView{o, act, 0.0f, o, false, false});
    }
  Batch batch(32, 2, 2);
  auto mean_rx = [&] {
    double m = 0;
    for (float x : rig->explorer->last_rx()) m += x;
    return m / 32.0;
  };
  rig->explorer->make_batch(s.views, batch);
  const double first = mean_rx();
  for (int k = 0; k < 300; ++k) rig->explorer->make_batch(s.views, batch);
  EXPECT_EQ(rig->learner->td_calls, 0) << "RND replaces the TD error in r_x";
  for (float x : rig->explorer->last_rx()) EXPECT_GE(x, 0.0f);
  EXPECT_GT(first, 0.0);
  EXPECT_LT(mean_rx(), 0.3 * first) << "first " << first << " last " << mean_rx();
  // Qx's rewards are RND's errors
  const auto rx = rig->explorer->last_rx();
  for (std::size_t i = 0; i < 32; ++i) EXPECT_EQ(rig->explorer->qx_batch().reward()[i], rx[i]);
}

TEST(QXploreAblations, SinglePolicyWithAnotherSourceIsAParamError) {
  for (const char* reward : {"reward_prediction", "rnd"}) {
    Params given;
    given.set("single_policy", true);
    given.set("reward", std::string(reward));
    try {
      config_from_params(apply_schema(make_schema(), given));
      FAIL() << reward;
    } catch (const ParamError& e) {
      EXPECT_EQ(e.key(), "single_policy");
    }
  }
  Params bad_eps;
  bad_eps.set("epsilon", 0.1);
  bad_eps.set("epsilon_final", 0.5);
  EXPECT_THROW(config_from_params(apply_schema(make_schema(), bad_eps)), ParamError);
}

// ---- episodes and reports -----------------------------------------------------------

TEST(QXploreReport, CountsEpisodesGoalsAndReportsRxAndQxMetrics) {
  auto rig = make_rig(config_with());
  const std::vector<float> o{0.0f, 0.0f}, a{0.0f, 0.0f};
  // actor 1: two episodes, the second ends at the goal
  rig->explorer->observe(1, TransitionView{o, a, -1.0f, o, false, false});
  rig->explorer->observe(1, TransitionView{o, a, -1.0f, o, false, true});
  rig->explorer->observe(1, TransitionView{o, a, 100.0f, o, true, false});
  EXPECT_EQ(rig->explorer->episodes(1).episodes(), 2u);
  EXPECT_EQ(rig->explorer->episodes(1).terminated(), 1u);
  EXPECT_DOUBLE_EQ(rig->explorer->episodes(1).recent_return(), 49.0);
  EXPECT_EQ(rig->explorer->episodes(0).episodes(), 0u);

  Streams s(rig->spec, 2, 50);
  Batch batch(16, 2, 2);
  rig->explorer->make_batch(s.views, batch);
  Metrics m;
  rig->explorer->report(m);
  std::map<std::string, double> got(m.values().begin(), m.values().end());
  for (const char* key : {"rx_mean", "rx_std", "rx_max", "q_actor/episodes", "q_actor/terminated", "q_actor/return",
                          "qx_actor/episodes", "qx_actor/terminated", "qx_actor/return", "qx/loss"})
    EXPECT_TRUE(got.count(key)) << key;
  for (const auto& [k, v] : got) EXPECT_TRUE(std::isfinite(v)) << k;
  EXPECT_EQ(got["qx_actor/terminated"], 1.0);
  EXPECT_EQ(got["qx/loss"], 1.5);
  double max_rx = 0;
  for (float x : rig->explorer->last_rx()) max_rx = std::max(max_rx, static_cast<double>(x));
  EXPECT_FLOAT_EQ(static_cast<float>(got["rx_max"]), static_cast<float>(max_rx));
  // r_x sums restart after a report
  Metrics again;
  rig->explorer->report(again);
  EXPECT_EQ(again.values()[0].first, "rx_mean");
  EXPECT_EQ(again.values()[0].second, 0.0);
}

// ---- checkpoints --------------------------------------------------------------------

// Drives a rig like the trainer: each actor acts and its transition is stored and
// observed, then batches, updates; returns everything observable.
std::vector<float> drive(Rig& rig, std::vector<std::unique_ptr<ReplayBuffer>>& streams, Rng& data, int iterations) {
  std::vector<ReplayBuffer*> views;
  for (auto& s : streams) views.push_back(s.get());
  const std::size_t obs_dim = rig.spec.observation.dim(), act_dim = rig.spec.action.dim();
  Batch batch(16, obs_dim, act_dim);
  std::vector<float> trace, obs(obs_dim), action(act_dim);
  for (int it = 0; it < iterations; ++it) {
    for (int a = 0; a < rig.explorer->num_actors(); ++a) {
      for (float& x : obs) x = data.uniform(-1, 1);
      rig.explorer->act(a, obs, action);
      trace.insert(trace.end(), action.begin(), action.end());
      const float r = data.uniform(-1, 1);
      const bool term = data.uniform() < 0.1f;
      streams[a]->add(obs, action, r, obs, term);
      rig.explorer->observe(a, TransitionView{obs, action, r, obs, term, false});
    }
    rig.explorer->make_batch(views, batch);
    trace.insert(trace.end(), batch.reward().begin(), batch.reward().end());
    const auto rx = rig.explorer->last_rx();
    trace.insert(trace.end(), rx.begin(), rx.end());
    rig.learner->update(batch);
    rig.explorer->update(views);
  }
  Metrics m;
  rig.explorer->report(m);
  for (const auto& [k, v] : m.values()) trace.push_back(static_cast<float>(v));
  return trace;
}

std::vector<std::unique_ptr<ReplayBuffer>> make_streams(const Rig& rig) {
  std::vector<std::unique_ptr<ReplayBuffer>> s;
  for (int a = 0; a < rig.explorer->num_actors(); ++a)
    s.push_back(std::make_unique<ReplayBuffer>(500, rig.spec.observation.dim(), rig.spec.action.dim()));
  return s;
}

struct ModeCase {
  std::string name;
  std::vector<std::pair<std::string, ParamValue>> values;
  bool discrete = false;
};

std::vector<ModeCase> all_modes() {
  return {{"td_abs", {}},
          {"td_signed", {{"reward", std::string("td_signed")}}},
          {"reward_prediction", {{"reward", std::string("reward_prediction")}}},
          {"rnd", {{"reward", std::string("rnd")}, {"rnd_hidden", std::int64_t{16}}, {"rnd_output", std::int64_t{8}}}},
          {"single_policy", {{"single_policy", true}}},
          {"single_policy_signed", {{"single_policy", true}, {"reward", std::string("td_signed")}}},
          {"uniform_noise", {{"noise", std::string("uniform")}, {"epsilon", 0.3}, {"epsilon_final", 0.3}}},
          {"discrete", {{"epsilon", 0.5}}, true},
          {"discrete_reward_prediction", {{"reward", std::string("reward_prediction")}}, true}};
}

TEST(QXploreCheckpoint, SaveThenLoadContinuesBitIdenticallyInEveryMode) {
  for (const auto& mode : all_modes()) {
    SCOPED_TRACE(mode.name);
    const EnvSpec spec = mode.discrete ? discrete_spec() : box_spec();
    auto original = make_rig(config_with(mode.values), spec, 11);
    auto streams = make_streams(*original);
    Rng data(21);
    drive(*original, streams, data, 12);

    ArchiveWriter w;
    auto ex_out = w.scope("explorer");
    original->explorer->save(ex_out);
    auto l_out = w.scope("learner");
    original->learner->save(l_out);
    std::vector<std::vector<std::uint8_t>> stream_bytes;
    for (std::size_t i = 0; i < streams.size(); ++i) {
      auto s_out = w.scope("stream" + std::to_string(i));
      streams[i]->save(s_out);
    }
    const auto bytes = w.serialize();

    auto restored = make_rig(config_with(mode.values), spec, 99);  // another seed: state must come from the archive
    auto restored_streams = make_streams(*restored);
    const auto reader = ArchiveReader::parse(bytes);
    restored->explorer->load(reader.scope("explorer"));
    restored->learner->load(reader.scope("learner"));
    for (std::size_t i = 0; i < restored_streams.size(); ++i)
      restored_streams[i]->load(reader.scope("stream" + std::to_string(i)));
    if (original->qx) {
      EXPECT_EQ(restored->qx->updates, original->qx->updates) << "Qx restored from its scope";
    }

    Rng data_copy = data;
    EXPECT_EQ(drive(*original, streams, data, 10), drive(*restored, restored_streams, data_copy, 10));
  }
}

TEST(QXploreCheckpoint, LoadRejectsAnotherLayout) {
  auto two = make_rig(config_with());
  ArchiveWriter w;
  two->explorer->save(w);
  auto single = make_rig(config_with({{"single_policy", true}}));
  EXPECT_THROW(single->explorer->load(ArchiveReader::from(w)), ArchiveError);
  auto signed_td = make_rig(config_with({{"reward", std::string("td_signed")}}));
  EXPECT_THROW(signed_td->explorer->load(ArchiveReader::from(w)), ArchiveError);
}

TEST(QXploreCheckpoint, SameSeedSameRunAnotherSeedDiffers) {
  auto a = make_rig(config_with(), box_spec(), 3), b = make_rig(config_with(), box_spec(), 3),
       c = make_rig(config_with(), box_spec(), 4);
  auto sa = make_streams(*a), sb = make_streams(*b), sc = make_streams(*c);
  Rng da(1), db(1), dc(1);
  const auto ta = drive(*a, sa, da, 8);
  EXPECT_EQ(ta, drive(*b, sb, db, 8));
  EXPECT_NE(ta, drive(*c, sc, dc, 8));
}

// ---- allocation ---------------------------------------------------------------------

#ifdef QXPLORE_COUNT_ALLOCS
TEST(QXploreAllocation, WarmStepsAllocateNothingInEveryMode) {
  for (const auto& mode : all_modes()) {
    SCOPED_TRACE(mode.name);
    auto rig = make_rig(config_with(mode.values), mode.discrete ? discrete_spec() : box_spec(), 5, 16);
    auto streams = make_streams(*rig);
    std::vector<ReplayBuffer*> views;
    for (auto& s : streams) views.push_back(s.get());
    const std::size_t act_dim = rig->spec.action.dim();
    Batch batch(16, 2, act_dim);
    std::vector<float> obs{0.1f, -0.2f}, action(act_dim);
    auto step = [&] {
      for (int a = 0; a < rig->explorer->num_actors(); ++a) {
        rig->explorer->act(a, obs, action);
        streams[a]->add(obs, action, 0.5f, obs, false);
        rig->explorer->observe(a, TransitionView{obs, action, 0.5f, obs, false, false});
      }
      rig->explorer->make_batch(views, batch);
      rig->learner->update(batch);
      rig->explorer->update(views);
    };
    for (int k = 0; k < 3; ++k) step();
    // the counter sees allocations at all
    g_allocs = 0;
    g_counting = true;
    auto probe = std::make_unique<std::vector<int>>(100);
    g_counting = false;
    ASSERT_GT(g_allocs.load(), 0);
    probe.reset();
    g_allocs = 0;
    g_counting = true;
    for (int k = 0; k < 5; ++k) step();
    g_counting = false;
    EXPECT_EQ(g_allocs.load(), 0);
  }
}
#endif

// ---- registration -------------------------------------------------------------------

TEST(QXplorePlugin, RegistersTheExplorerWithThePapersDefaults) {
  const PluginDescriptor* d = xplore_plugin_descriptor();
  ASSERT_NE(d, nullptr);
  EXPECT_STREQ(d->plugin_name, "qxplore");
  const auto& entries = d->components()->entries();
  ASSERT_EQ(entries.size(), 1u);
  EXPECT_EQ(entries[0].id, "qxplore-v1");
  EXPECT_EQ(entries[0].kind, ComponentKind::explorer);
  const Params p = apply_schema(entries[0].schema, Params{});
  EXPECT_DOUBLE_EQ(p.get_real("ratio_q"), 0.75);
  EXPECT_DOUBLE_EQ(p.get_real("ratio_qx"), 0.75);
  EXPECT_EQ(p.get_string("reward"), "td_abs");
  EXPECT_FALSE(p.get_bool("single_policy"));
  for (const auto& spec : entries[0].schema.specs()) EXPECT_FALSE(spec.doc.empty()) << spec.name;
  Params bad;
  bad.set("reward", std::string("novelty"));
  EXPECT_THROW(apply_schema(entries[0].schema, bad), ParamError);
}

TEST(QXplorePlugin, FactoryBuildsAWorkingExplorer) {
  const auto& entry = xplore_plugin_descriptor()->components()->entries()[0];
  FakeLearner learner({0.0f});
  std::shared_ptr<FakeLearner> qx;
  ExplorerContext ctx;
  ctx.spec = discrete_spec();
  ctx.learner = &learner;
  ctx.rng = Rng(1);
  ctx.batch_size = 4;
  ctx.make_learner = [&](const Params&, const std::string&) {
    qx = std::make_shared<FakeLearner>(std::vector<float>{2.0f});
    return qx;
  };
  auto ex = entry.make_explorer(apply_schema(entry.schema, Params{}), ctx);
  ASSERT_NE(ex, nullptr);
  EXPECT_EQ(ex->num_actors(), 2);
  ASSERT_NE(qx, nullptr);
}

}  // namespace
}  // namespace xplore::qxplore
