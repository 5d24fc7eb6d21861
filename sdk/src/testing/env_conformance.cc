// SPDX-License-Identifier: MIT
// The Env conformance suite: Gymnasium's check_env, ported to Xplore's interface.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "xplore/testing/conformance.h"

namespace xplore::testing {

// The case registry lives beside the suite so that linking a program that adds cases
// (from the static conformance library) also links this suite's instantiation.
std::vector<EnvCase>& env_store() {
  static std::vector<EnvCase> v;
  return v;
}
void add_env_case(EnvCase c) { env_store().push_back(std::move(c)); }
const std::vector<EnvCase>& env_cases() { return env_store(); }

namespace {

class EnvConformance : public ::testing::TestWithParam<EnvCase> {
 protected:
  std::shared_ptr<Env> make() {
    auto env = GetParam().make();
    if (!env) throw std::runtime_error("factory returned no env");
    return env;
  }

  // The env's episode measures now, appended to a trace; a NaN (no value yet, right after
  // a reset) as a fixed stand-in, so that two traces compare equal where both have none.
  static void add_measures(const Env& env, std::vector<double>& trace) {
    std::vector<double> m(env.spec().episode_measures.size(), std::nan(""));
    env.measure_episode(m);
    for (double v : m) trace.push_back(std::isnan(v) ? -3.25e38 : v);
  }

  // A rollout of `steps` random actions (drawn from a fixed stream) after reset(seed);
  // observations, rewards and episode measures in one flat vector, episodes restarted as
  // they end.
  static std::vector<double> rollout(Env& env, std::uint64_t seed, int steps) {
    const auto& spec = env.spec();
    std::vector<float> obs(spec.observation.dim()), act(spec.action.dim());
    std::vector<double> trace;
    Rng actions(1234);
    env.reset(seed, obs);
    trace.insert(trace.end(), obs.begin(), obs.end());
    for (int t = 0; t < steps; ++t) {
      spec.action.sample(actions, act);
      const StepResult r = env.step(act, obs);
      trace.insert(trace.end(), obs.begin(), obs.end());
      trace.push_back(r.reward);
      add_measures(env, trace);
      if (r.terminated || r.truncated) env.reset(std::nullopt, obs);
    }
    return trace;
  }
};

TEST_P(EnvConformance, spaces_well_formed) {
  auto env = make();
  const auto& spec = env->spec();
  EXPECT_EQ(spec.observation.validate(), "") << "observation space";
  EXPECT_TRUE(spec.observation.is_box()) << "observations must be a Box";
  EXPECT_EQ(spec.action.validate(), "") << "action space";
  EXPECT_GT(spec.max_episode_steps, 0) << "an episode limit must be declared";
  if (spec.goal) {
    EXPECT_GT(spec.goal->goal_dim, 0u);
    EXPECT_LE(spec.goal->achieved_offset + spec.goal->goal_dim, spec.observation.dim());
    EXPECT_LE(spec.goal->desired_offset + spec.goal->goal_dim, spec.observation.dim());
  }
  if (!spec.observation_shape.empty()) {
    std::size_t product = 1;
    for (std::size_t d : spec.observation_shape) product *= d;
    EXPECT_EQ(spec.observation_shape.size(), 3u) << "an image shape is (height, width, channels)";
    EXPECT_EQ(product, spec.observation.dim()) << "observation_shape does not multiply to the observation size";
  }
  EXPECT_EQ(check_measure_names(spec.episode_measures), "") << "spec().episode_measures";
}

// An env that names episode measures writes a finite value for each after every step
// (into a buffer filled with NaN first, so one it leaves unwritten fails); right after a
// reset it may leave one NaN that it has no value of yet.
TEST_P(EnvConformance, episode_measures_are_finite) {
  auto env = make();
  const auto& spec = env->spec();
  if (spec.episode_measures.empty()) GTEST_SKIP() << "the env measures nothing over its episodes";
  std::vector<float> obs(spec.observation.dim()), act(spec.action.dim());
  std::vector<double> m(spec.episode_measures.size());
  auto check = [&](const std::string& when) {
    std::fill(m.begin(), m.end(), std::nan(""));
    env->measure_episode(m);
    for (std::size_t k = 0; k < m.size(); ++k)
      ASSERT_TRUE(std::isfinite(m[k])) << "episode measure " << spec.episode_measures[k] << " is " << m[k] << " " << when;
  };
  Rng rng(9);
  env->reset(4, obs);
  for (int t = 0; t < 300; ++t) {
    spec.action.sample(rng, act);
    const StepResult r = env->step(act, obs);
    check("after step " + std::to_string(t));
    if (r.terminated || r.truncated) env->reset(std::nullopt, obs);
  }
}

TEST_P(EnvConformance, reset_observation_inside_space) {
  auto env = make();
  std::vector<float> obs(env->spec().observation.dim());
  for (std::uint64_t seed = 0; seed < 10; ++seed) {
    env->reset(seed, obs);
    EXPECT_TRUE(env->spec().observation.contains(obs)) << "reset(seed " << seed << ") observation outside "
                                                       << env->spec().observation.describe();
  }
}

TEST_P(EnvConformance, step_observations_inside_space_and_rewards_finite) {
  auto env = make();
  const auto& spec = env->spec();
  std::vector<float> obs(spec.observation.dim()), act(spec.action.dim());
  Rng rng(7);
  env->reset(3, obs);
  for (int t = 0; t < 300; ++t) {
    spec.action.sample(rng, act);
    const StepResult r = env->step(act, obs);
    ASSERT_TRUE(std::isfinite(r.reward)) << "reward at step " << t << " is " << r.reward;
    ASSERT_TRUE(spec.observation.contains(obs)) << "observation at step " << t << " outside "
                                                << spec.observation.describe();
    if (!std::isnan(r.is_success)) {
      ASSERT_TRUE(r.is_success == 0.0f || r.is_success == 1.0f);
    }
    if (r.terminated || r.truncated) env->reset(std::nullopt, obs);
  }
}

TEST_P(EnvConformance, same_seed_gives_same_rollout) {
  auto a = make();
  auto b = make();
  const int steps = std::min(2 * a->spec().max_episode_steps + 5, 400);
  EXPECT_EQ(rollout(*a, 42, steps), rollout(*b, 42, steps)) << "two instances, same seed";
  EXPECT_EQ(rollout(*a, 42, steps), rollout(*a, 42, steps)) << "one instance reset twice with the same seed";
}

TEST_P(EnvConformance, another_seed_changes_rollout) {
  auto env = make();
  if (!env->spec().seed_sensitive) GTEST_SKIP() << "the env declares rollouts that do not depend on the seed";
  const int steps = std::min(2 * env->spec().max_episode_steps + 5, 400);
  const auto first = rollout(*env, 1, steps);
  bool differs = false;
  for (std::uint64_t seed = 2; seed < 6 && !differs; ++seed) differs = rollout(*env, seed, steps) != first;
  EXPECT_TRUE(differs) << "seeds 1 to 5 all gave the same rollout";
}

TEST_P(EnvConformance, step_before_reset_is_an_error) {
  auto env = make();
  std::vector<float> obs(env->spec().observation.dim()), act(env->spec().action.dim(), 0.0f);
  if (env->spec().action.is_box())
    for (std::size_t i = 0; i < act.size(); ++i)
      act[i] = 0.5f * (env->spec().action.low()[i] + env->spec().action.high()[i]);
  EXPECT_THROW(env->step(act, obs), EnvUsageError);
}

TEST_P(EnvConformance, wrong_action_size_is_an_error) {
  auto env = make();
  std::vector<float> obs(env->spec().observation.dim()), act(env->spec().action.dim() + 1, 0.0f);
  env->reset(0, obs);
  EXPECT_THROW(env->step(act, obs), EnvUsageError);
}

TEST_P(EnvConformance, truncates_at_the_limit) {
  auto env = make();
  const auto& spec = env->spec();
  std::vector<float> obs(spec.observation.dim()), act(spec.action.dim());
  // Episodes under random actions, then under constant ones (each of the first discrete
  // actions; a box's low corner, middle and high corner), until one runs to the limit: an
  // episode must never run past max_episode_steps, may be truncated only there, and one
  // that reaches it without terminating must be truncated there. Envs that end every
  // episode early under all of these are reported as skipped, not passed.
  std::vector<std::vector<float>> constants;
  if (spec.action.is_discrete()) {
    for (std::int64_t a = 0; a < std::min<std::int64_t>(spec.action.n(), 4); ++a)
      constants.push_back({static_cast<float>(a)});
  } else {
    for (float where : {0.0f, 0.5f, 1.0f}) {
      std::vector<float> c(act.size());
      for (std::size_t i = 0; i < c.size(); ++i)
        c[i] = spec.action.low()[i] + where * (spec.action.high()[i] - spec.action.low()[i]);
      constants.push_back(c);
    }
  }
  Rng rng(11);
  bool truncation_seen = false;
  int episodes = 0;
  const int policies = 1 + static_cast<int>(constants.size());
  for (int policy = 0; policy < policies && !truncation_seen; ++policy) {
    for (int episode = 0; episode < (policy == 0 ? 3 : 1); ++episode, ++episodes) {
      env->reset(100 + episodes, obs);
      int t = 0;
      StepResult r;
      do {
        if (policy == 0) spec.action.sample(rng, act);
        else act = constants[policy - 1];
        r = env->step(act, obs);
        ++t;
        ASSERT_LE(t, spec.max_episode_steps) << "episode ran past max_episode_steps";
      } while (!r.terminated && !r.truncated);
      if (r.truncated && !r.terminated) {
        ASSERT_EQ(t, spec.max_episode_steps) << "truncated before the limit";
        truncation_seen = true;
      }
      EXPECT_THROW(env->step(act, obs), EnvUsageError) << "step after the episode ended";
    }
  }
  if (!truncation_seen)
    GTEST_SKIP() << "all " << episodes << " episodes (random and constant actions) terminated before max_episode_steps ("
                 << spec.max_episode_steps << "): truncation not seen";
}

TEST_P(EnvConformance, saved_state_continues_identically) {
  auto env = make();
  const auto& spec = env->spec();
  std::vector<float> obs(spec.observation.dim()), act(spec.action.dim());
  Rng rng(21);
  env->reset(5, obs);
  // step into the episode, then save mid-way
  const int before = std::max(1, spec.max_episode_steps / 3);
  for (int t = 0; t < before; ++t) {
    spec.action.sample(rng, act);
    const StepResult r = env->step(act, obs);
    if (r.terminated || r.truncated) env->reset(std::nullopt, obs);
  }
  ArchiveWriter w;
  if (!env->save_state(w)) GTEST_SKIP() << "the env does not save its state (checkpoints wait for episode ends)";
  const auto bytes = w.serialize();
  auto continue_from = [&](Env& e, Rng actions) {
    std::vector<float> o(spec.observation.dim()), a(spec.action.dim());
    std::vector<double> trace;
    add_measures(e, trace);
    for (int t = 0; t < spec.max_episode_steps + 5; ++t) {
      spec.action.sample(actions, a);
      const StepResult r = e.step(a, o);
      trace.insert(trace.end(), o.begin(), o.end());
      trace.push_back(r.reward);
      trace.push_back(r.terminated ? 1.0f : 0.0f);
      add_measures(e, trace);
      if (r.terminated || r.truncated) e.reset(std::nullopt, o);
    }
    return trace;
  };
  const auto original = continue_from(*env, rng);
  auto restored = make();
  restored->load_state(ArchiveReader::parse(bytes));
  EXPECT_EQ(continue_from(*restored, rng), original) << "a fresh env loaded from the saved state diverges";
}

// An env that renders gives a frame of the size it reports, twice the same for one state,
// and rendering does not change what the env does next.
TEST_P(EnvConformance, render_is_consistent_and_side_effect_free) {
  auto env = make();
  const auto& spec = env->spec();
  std::vector<float> obs(spec.observation.dim()), act(spec.action.dim());
  env->reset(3, obs);
  Frame first, second;
  if (!env->render(64, 48, first)) GTEST_SKIP() << "this env does not render";
  ASSERT_GT(first.width, 0);
  ASSERT_GT(first.height, 0);
  ASSERT_EQ(first.rgb.size(), static_cast<std::size_t>(first.width) * first.height * 3) << "frame size";
  ASSERT_TRUE(env->render(64, 48, second));
  EXPECT_EQ(first.rgb, second.rgb) << "two renders of one state differ";
  auto plain = make();
  plain->reset(3, obs);
  Rng a(8), b(8);
  std::vector<float> obs_plain(obs.size());
  for (int t = 0; t < 10; ++t) {
    spec.action.sample(a, act);
    const StepResult r1 = env->step(act, obs);
    env->render(64, 48, first);
    spec.action.sample(b, act);
    const StepResult r2 = plain->step(act, obs_plain);
    ASSERT_EQ(obs, obs_plain) << "rendering changed the observation at step " << t;
    ASSERT_EQ(r1.reward, r2.reward) << "rendering changed the reward at step " << t;
    if (r1.terminated || r1.truncated) break;
  }
}

TEST_P(EnvConformance, goal_reward_matches_step) {
  auto env = make();
  const auto& spec = env->spec();
  if (!spec.goal) GTEST_SKIP() << "not a goal environment";
  std::vector<float> obs(spec.observation.dim()), act(spec.action.dim());
  Rng rng(5);
  env->reset(9, obs);
  for (int t = 0; t < 20; ++t) {
    spec.action.sample(rng, act);
    const StepResult r = env->step(act, obs);
    const auto& g = *spec.goal;
    const float again = env->compute_reward(std::span<const float>(obs).subspan(g.achieved_offset, g.goal_dim),
                                            std::span<const float>(obs).subspan(g.desired_offset, g.goal_dim));
    EXPECT_FLOAT_EQ(again, r.reward) << "compute_reward differs from step's reward at step " << t;
    if (r.terminated || r.truncated) break;
  }
}

}  // namespace

GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(EnvConformance);
INSTANTIATE_TEST_SUITE_P(Env, EnvConformance, ::testing::ValuesIn(env_cases()), [](const auto& info) { return test_name(info.param.name, info.index); });

}  // namespace xplore::testing
