// SPDX-License-Identifier: MIT
// Unit tests of the td3_cem-v1 learner: registration, checkpoints, TD errors, learning on
// toy problems, rejection of discrete actions, determinism and allocation-free updates.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "td3_cem.h"
#include "xplore/plugin.h"

extern "C" const xplore::PluginDescriptor* xplore_plugin_descriptor();

// ---- allocation counting (glibc: the executable's malloc wins over libc's) ------------

#include "support/count_allocations.h"
#ifdef XPLORE_COUNT_ALLOCS
#define TD3_CEM_COUNT_ALLOCS 1
#endif

namespace xplore::td3_cem {
namespace {

// ---- helpers ------------------------------------------------------------------------

struct Setting {
  std::string key;
  ParamValue value;
};

EnvSpec box_spec(int obs_dim, std::vector<float> low, std::vector<float> high) {
  EnvSpec spec;
  spec.observation = Space::box(static_cast<std::size_t>(obs_dim), -10.0f, 10.0f);
  spec.action = Space::box(std::move(low), std::move(high));
  spec.max_episode_steps = 100;
  return spec;
}

// The default test env: 3-dim observations, 2-dim actions with asymmetric bounds.
EnvSpec default_spec() { return box_spec(3, {-2.0f, 0.0f}, {2.0f, 1.0f}); }

Params resolve(const std::vector<Setting>& settings) {
  Params given;
  for (const auto& s : settings) given.set(s.key, s.value);
  return apply_schema(make_schema(), given);
}

// Small networks keep the tests fast; settings override these.
std::vector<Setting> small(std::vector<Setting> extra = {}) {
  std::vector<Setting> s{{"hidden", std::int64_t{32}}, {"cem_samples", std::int64_t{16}},
                         {"cem_elites", std::int64_t{4}}};
  for (auto& e : extra) {
    auto it = std::find_if(s.begin(), s.end(), [&](const Setting& x) { return x.key == e.key; });
    if (it != s.end()) it->value = e.value;
    else s.push_back(e);
  }
  return s;
}

std::unique_ptr<Td3Cem> make(const std::vector<Setting>& settings, std::uint64_t seed,
                             const EnvSpec& spec = default_spec()) {
  LearnerContext ctx{spec, Rng(seed).derive("learner"), 1, "learner"};
  auto learner = make_learner(resolve(settings), ctx);
  return std::unique_ptr<Td3Cem>(static_cast<Td3Cem*>(learner.release()));
}

// A batch of random transitions with actions in the spec's env units.
Batch random_batch(const EnvSpec& spec, int rows, std::uint64_t seed, float terminal_fraction = 0.25f) {
  Rng rng(seed);
  Batch b(static_cast<std::size_t>(rows), spec.observation.dim(), spec.action.dim());
  for (int r = 0; r < rows; ++r) {
    for (float& x : b.obs(r)) x = rng.uniform(-1.0f, 1.0f);
    for (float& x : b.next_obs(r)) x = rng.uniform(-1.0f, 1.0f);
    auto a = b.action(r);
    for (std::size_t j = 0; j < a.size(); ++j) a[j] = rng.uniform(spec.action.low()[j], spec.action.high()[j]);
    b.reward()[r] = rng.uniform(-1.0f, 1.0f);
    b.terminated()[r] = rng.uniform() < terminal_fraction ? 1.0f : 0.0f;
  }
  return b;
}

std::vector<std::uint8_t> snapshot(const Learner& l) {
  ArchiveWriter w;
  l.save(w);
  return w.serialize();
}

std::vector<float> act_once(Learner& l, std::span<const float> obs, int act_dim) {
  std::vector<float> a(static_cast<std::size_t>(act_dim));
  l.act(obs, ActMode::greedy, a);
  return a;
}

double report_value(Learner& l, const std::string& name) {
  Metrics m;
  l.report(m);
  for (const auto& [k, v] : m.values())
    if (k == name) return v;
  ADD_FAILURE() << "no metric " << name;
  return 0;
}

const std::vector<std::string> kPolicies{"cem", "actor"};

// ---- registration and parameters ----------------------------------------------------

TEST(Td3CemPlugin, RegistersOneLearnerWithDocumentedSchema) {
  const PluginDescriptor* d = xplore_plugin_descriptor();
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(d->abi_version, kAbiVersion);
  EXPECT_STREQ(d->plugin_name, "td3_cem");
  const auto& entries = d->components()->entries();
  ASSERT_EQ(entries.size(), 1u);
  EXPECT_EQ(entries[0].id, "td3_cem-v1");
  EXPECT_EQ(entries[0].kind, ComponentKind::learner);
  ASSERT_TRUE(entries[0].make_learner);
  for (const char* key : {"hidden", "layers", "lr", "actor_lr", "gamma", "tau", "policy_delay", "target_noise",
                          "target_noise_clip", "cem_samples", "cem_elites", "cem_iterations", "policy"}) {
    const ParamSpec* spec = entries[0].schema.find(key);
    ASSERT_NE(spec, nullptr) << key;
    EXPECT_FALSE(spec->doc.empty()) << key;
  }
  // the factory works through the registry too
  LearnerContext ctx{default_spec(), Rng(1), 1, "learner"};
  auto learner = entries[0].make_learner(apply_schema(entries[0].schema, Params{}), ctx);
  ASSERT_NE(learner, nullptr);
}

TEST(Td3CemPlugin, DefaultsFollowCgp) {
  const Config c = config_from_params(resolve({}));
  EXPECT_EQ(c.hidden, 256);
  EXPECT_EQ(c.layers, 2);
  EXPECT_FLOAT_EQ(c.lr, 1e-3f);
  EXPECT_FLOAT_EQ(c.gamma, 0.99f);
  EXPECT_FLOAT_EQ(c.tau, 0.005f);
  EXPECT_EQ(c.policy_delay, 2);
  EXPECT_FLOAT_EQ(c.target_noise, 0.2f);
  EXPECT_FLOAT_EQ(c.target_noise_clip, 0.5f);
  EXPECT_EQ(c.cem_samples, 64);
  EXPECT_EQ(c.cem_elites, 6);
  EXPECT_EQ(c.cem_iterations, 2);
  EXPECT_EQ(c.policy, PolicyKind::cem);
}

TEST(Td3CemPlugin, BoundsAndChoicesAreEnforced) {
  EXPECT_THROW(resolve({{"gamma", 1.5}}), ParamError);
  EXPECT_THROW(resolve({{"lr", 0.0}}), ParamError);
  EXPECT_THROW(resolve({{"policy_delay", std::int64_t{0}}}), ParamError);
  EXPECT_THROW(resolve({{"policy", std::string("sac")}}), ParamError);
  try {
    config_from_params(resolve({{"cem_samples", std::int64_t{4}}, {"cem_elites", std::int64_t{8}}}));
    FAIL() << "more elites than samples was accepted";
  } catch (const ParamError& e) {
    EXPECT_EQ(e.key(), "cem_elites");
  }
}

TEST(Td3CemPlugin, RejectsDiscreteActionsWithAClearMessage) {
  EnvSpec spec;
  spec.observation = Space::box(4, -1.0f, 1.0f);
  spec.action = Space::discrete(6);
  try {
    make({}, 1, spec);
    FAIL() << "a Discrete action space was accepted";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("Box"), std::string::npos) << msg;
    EXPECT_NE(msg.find("Discrete"), std::string::npos) << msg;
    EXPECT_NE(msg.find("td3_cem-v1"), std::string::npos) << msg;
  }
}

TEST(Td3CemPlugin, RejectsUnboundedActions) {
  const float inf = std::numeric_limits<float>::infinity();
  EXPECT_THROW(make(small(), 1, box_spec(2, {-1.0f}, {inf})), std::invalid_argument);
}

// ---- acting -------------------------------------------------------------------------

TEST(Td3Cem, ActionsLieInsideTheEnvBounds) {
  for (const auto& policy : kPolicies) {
    auto l = make(small({{"policy", policy}}), 3);
    const EnvSpec spec = default_spec();
    Rng rng(9);
    for (int k = 0; k < 50; ++k) {
      std::vector<float> obs{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)};
      for (ActMode mode : {ActMode::greedy, ActMode::behaviour}) {
        std::vector<float> a(2);
        l->act(obs, mode, a);
        EXPECT_TRUE(spec.action.contains(a)) << policy << ": " << a[0] << ", " << a[1];
      }
    }
  }
}

TEST(Td3Cem, ActionUnitsRoundTrip) {
  auto l = make(small(), 1);
  const float env[2] = {-1.0f, 0.75f};
  float norm[2], back[2];
  l->to_normalised(env, norm);
  EXPECT_FLOAT_EQ(norm[0], -0.5f);
  EXPECT_FLOAT_EQ(norm[1], 0.5f);
  l->to_env_units(norm, back);
  EXPECT_FLOAT_EQ(back[0], env[0]);
  EXPECT_FLOAT_EQ(back[1], env[1]);
}

// ---- checkpoints and determinism ----------------------------------------------------

TEST(Td3Cem, SaveLoadRoundTripContinuesIdentically) {
  for (const auto& policy : kPolicies) {
    SCOPED_TRACE(policy);
    const auto settings = small({{"policy", policy}, {"tau", 0.1}});
    const EnvSpec spec = default_spec();
    auto a = make(settings, 11);
    for (int k = 0; k < 5; ++k) a->update(random_batch(spec, 32, 100 + k));
    const std::vector<float> obs{0.3f, -0.2f, 0.9f};
    act_once(*a, obs, 2);

    // restore into a learner made from another seed
    auto b = make(settings, 999);
    ASSERT_NE(act_once(*b, obs, 2), act_once(*a, obs, 2)) << "seeds should differ before loading";
    const auto bytes = snapshot(*a);
    b->load(ArchiveReader::parse(bytes));
    EXPECT_EQ(snapshot(*b), bytes);
    EXPECT_EQ(b->num_updates(), a->num_updates());

    // the same actions, TD errors and training from here on
    for (int k = 0; k < 3; ++k) EXPECT_EQ(act_once(*a, obs, 2), act_once(*b, obs, 2));
    for (int k = 0; k < 5; ++k) {
      const Batch batch = random_batch(spec, 32, 200 + k);
      a->update(batch);
      b->update(batch);
      std::vector<float> ta(32), tb(32);
      a->td_error(batch, ta);
      b->td_error(batch, tb);
      EXPECT_EQ(ta, tb);
    }
    EXPECT_EQ(snapshot(*a), snapshot(*b));
    EXPECT_EQ(act_once(*a, obs, 2), act_once(*b, obs, 2));
    // the report after resuming matches too
    EXPECT_EQ(report_value(*a, "critic_loss"), report_value(*b, "critic_loss"));
  }
}

TEST(Td3Cem, LoadRejectsAnotherPolicy) {
  auto cem = make(small(), 1);
  auto actor = make(small({{"policy", std::string("actor")}}), 1);
  EXPECT_THROW(actor->load(ArchiveReader::parse(snapshot(*cem))), ArchiveError);
}

TEST(Td3Cem, SameSeedGivesIdenticalRunsAndAnotherSeedDiffers) {
  for (const auto& policy : kPolicies) {
    SCOPED_TRACE(policy);
    const auto settings = small({{"policy", policy}});
    const EnvSpec spec = default_spec();
    auto a = make(settings, 5), b = make(settings, 5), c = make(settings, 6);
    const std::vector<float> obs{0.1f, 0.2f, 0.3f};
    for (int k = 0; k < 6; ++k) {
      const Batch batch = random_batch(spec, 16, 300 + k);
      a->update(batch);
      b->update(batch);
      c->update(batch);
      EXPECT_EQ(act_once(*a, obs, 2), act_once(*b, obs, 2));
      act_once(*c, obs, 2);
    }
    EXPECT_EQ(snapshot(*a), snapshot(*b));
    EXPECT_NE(snapshot(*a), snapshot(*c));
  }
}

// ---- TD error -----------------------------------------------------------------------

TEST(Td3Cem, TdErrorIsQ1MinusTheUnsmoothedClippedDoubleQTarget) {
  for (const auto& policy : kPolicies) {
    SCOPED_TRACE(policy);
    // big tau and delay 1 so the targets move away from the online networks
    const auto settings = small({{"policy", policy}, {"tau", 0.5}, {"policy_delay", std::int64_t{1}},
                                 {"gamma", 0.9}, {"lr", 1e-2}});
    const EnvSpec spec = default_spec();
    auto a = make(settings, 21), b = make(settings, 21);
    for (int k = 0; k < 4; ++k) {
      const Batch batch = random_batch(spec, 16, 400 + k);
      a->update(batch);
      b->update(batch);
    }
    const int n = 24;
    const Batch batch = random_batch(spec, n, 77, 0.3f);

    // the next actions td_error will use (a and b share their state, RNG included)
    std::vector<float> next_act(n * 2);
    a->target_actions(batch.next_obs_data(), n, next_act.data());
    std::vector<float> delta(n);
    b->td_error(batch, delta);

    // recompute by hand from copies of b's networks
    nn::Mlp q1 = b->critic(0), q1t = b->target_critic(0), q2t = b->target_critic(1);
    nn::Mlp actor_t = b->target_actor();
    EXPECT_NE(q1.params()[0], q1t.params()[0]) << "targets should differ from the online critic";
    const float gamma = 0.9f;
    int terminal_rows = 0;
    for (int r = 0; r < n; ++r) {
      std::vector<float> sa, sa_next;
      for (float x : batch.obs(r)) sa.push_back(x);
      for (int j = 0; j < 2; ++j) {
        const float lo = spec.action.low()[j], hi = spec.action.high()[j];
        sa.push_back(2.0f * (batch.action(r)[j] - lo) / (hi - lo) - 1.0f);
      }
      std::vector<float> an(next_act.begin() + 2 * r, next_act.begin() + 2 * r + 2);
      if (policy == "actor") {
        const auto out = actor_t.forward(batch.next_obs(r).data(), 1);
        EXPECT_NEAR(out[0], an[0], 1e-6f);
        EXPECT_NEAR(out[1], an[1], 1e-6f);
      }
      for (float x : batch.next_obs(r)) sa_next.push_back(x);
      sa_next.insert(sa_next.end(), an.begin(), an.end());
      const float q = q1.forward(sa.data(), 1)[0];
      const float next_q = std::min(q1t.forward(sa_next.data(), 1)[0], q2t.forward(sa_next.data(), 1)[0]);
      const float done = batch.terminated()[r];
      terminal_rows += done > 0.5f;
      const float y = batch.reward()[r] + gamma * (1.0f - done) * next_q;
      EXPECT_NEAR(delta[r], q - y, 1e-4f * (1.0f + std::abs(q - y))) << "row " << r;
    }
    EXPECT_GT(terminal_rows, 0);
    EXPECT_LT(terminal_rows, n);
  }
}

TEST(Td3Cem, TdErrorWithoutBootstrapIsQ1MinusReward) {
  auto l = make(small({{"gamma", 0.0}}), 2);
  const EnvSpec spec = default_spec();
  const Batch batch = random_batch(spec, 8, 5);
  std::vector<float> delta(8);
  l->td_error(batch, delta);
  nn::Mlp q1 = l->critic(0);
  for (int r = 0; r < 8; ++r) {
    float sa[5];
    float an[2];
    l->to_normalised(batch.action(r).data(), an);
    std::copy(batch.obs(r).begin(), batch.obs(r).end(), sa);
    std::copy(an, an + 2, sa + 3);
    EXPECT_NEAR(delta[r], q1.forward(sa, 1)[0] - batch.reward()[r], 1e-5f);
  }
}

// ---- learning -----------------------------------------------------------------------

TEST(Td3Cem, CriticRegressesToTheRewardWithGammaZero) {
  const EnvSpec spec = default_spec();
  auto l = make(small({{"gamma", 0.0}, {"hidden", std::int64_t{64}}}), 4);
  // a fixed batch whose reward is a smooth function of state and action
  Batch batch = random_batch(spec, 64, 8);
  for (int r = 0; r < 64; ++r)
    batch.reward()[r] = batch.obs(r)[0] * batch.action(r)[0] + 0.5f * batch.obs(r)[1] - batch.action(r)[1];
  l->update(batch);
  const double first = report_value(*l, "critic_loss");
  for (int k = 0; k < 600; ++k) l->update(batch);
  report_value(*l, "critic_loss");
  for (int k = 0; k < 20; ++k) l->update(batch);
  const double last = report_value(*l, "critic_loss");
  EXPECT_TRUE(std::isfinite(first) && std::isfinite(last));
  EXPECT_LT(last, 0.02 * first) << "first " << first << ", last " << last;
  // td_error is the residual of the fitted critic
  std::vector<float> delta(64);
  l->td_error(batch, delta);
  double mse = 0;
  for (float d : delta) mse += d * d;
  EXPECT_LT(mse / 64, 0.02 * first);
}

// Toy bandit in one action dimension with bounds [-2, 2]: reward -(a - 0.5)^2, terminal.
void train_toy_bandit(Td3Cem& l, const EnvSpec& spec, int updates) {
  Rng rng(17);
  Batch b(64, 1, 1);
  for (int k = 0; k < updates; ++k) {
    for (int r = 0; r < 64; ++r) {
      const float s = rng.uniform(-1.0f, 1.0f);
      const float a = rng.uniform(spec.action.low()[0], spec.action.high()[0]);
      b.obs(r)[0] = s;
      b.next_obs(r)[0] = s;
      b.action(r)[0] = a;
      b.reward()[r] = -(a - 0.5f) * (a - 0.5f);
      b.terminated()[r] = 1.0f;
    }
    l.update(b);
  }
}

TEST(Td3Cem, CemGreedyActionFindsTheMaximumOfALearntQ) {
  const EnvSpec spec = box_spec(1, {-2.0f}, {2.0f});
  auto l = make({{"hidden", std::int64_t{64}}}, 8, spec);  // default CEM 64/6/2
  train_toy_bandit(*l, spec, 800);
  for (float s : {-0.8f, 0.0f, 0.7f}) {
    const float obs[1] = {s};
    const auto a = act_once(*l, obs, 1);
    EXPECT_NEAR(a[0], 0.5f, 0.15f) << "state " << s;
  }
}

TEST(Td3Cem, ActorPolicyLearnsTheMaximumOfALearntQ) {
  const EnvSpec spec = box_spec(1, {-2.0f}, {2.0f});
  auto l = make({{"hidden", std::int64_t{64}}, {"policy", std::string("actor")}, {"policy_delay", std::int64_t{1}}},
                8, spec);
  train_toy_bandit(*l, spec, 1500);
  for (float s : {-0.8f, 0.0f, 0.7f}) {
    const float obs[1] = {s};
    const auto a = act_once(*l, obs, 1);
    EXPECT_NEAR(a[0], 0.5f, 0.2f) << "state " << s;
  }
  EXPECT_TRUE(std::isfinite(report_value(*l, "actor_loss")));
}

// ---- reports and hot-path allocations -----------------------------------------------

TEST(Td3Cem, ReportAveragesSinceTheLastReport) {
  auto l = make(small({{"policy", std::string("actor")}}), 1);
  const Batch batch = random_batch(default_spec(), 8, 1);
  l->update(batch);
  l->update(batch);
  Metrics m;
  l->report(m);
  ASSERT_EQ(m.values().size(), 3u);
  for (const auto& [k, v] : m.values()) EXPECT_TRUE(std::isfinite(v)) << k;
  Metrics again;
  l->report(again);
  for (const auto& [k, v] : again.values()) EXPECT_TRUE(std::isnan(v)) << k << " should be empty after a report";
}

TEST(Td3Cem, RejectsBatchesOfTheWrongShape) {
  auto l = make(small(), 1);
  Batch wrong(4, 2, 2);
  EXPECT_THROW(l->update(wrong), std::invalid_argument);
  Batch right(4, 3, 2);
  std::vector<float> too_short(3);
  EXPECT_THROW(l->td_error(right, too_short), std::invalid_argument);
}

#ifdef TD3_CEM_COUNT_ALLOCS
TEST(Td3Cem, WarmUpdatesActsAndTdErrorsDoNotAllocate) {
  for (const auto& policy : kPolicies) {
    SCOPED_TRACE(policy);
    auto l = make(small({{"policy", policy}, {"policy_delay", std::int64_t{1}}}), 1);
    const Batch batch = random_batch(default_spec(), 32, 3);
    std::vector<float> delta(32), action(2);
    const std::vector<float> obs{0.1f, 0.2f, 0.3f};
    // warm up every path once
    for (int k = 0; k < 2; ++k) {
      l->update(batch);
      l->td_error(batch, delta);
      l->act(obs, ActMode::greedy, action);
    }
    g_allocs = 0;
    g_counting = true;
    for (int k = 0; k < 3; ++k) {
      l->update(batch);
      l->td_error(batch, delta);
      l->act(obs, ActMode::greedy, action);
    }
    g_counting = false;
    EXPECT_EQ(g_allocs.load(), 0);
  }
}
#endif

}  // namespace
}  // namespace xplore::td3_cem
