// SPDX-License-Identifier: MIT
// Unit tests of the classic envs' physics, rewards, episode protocol and registration.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <set>
#include <string>
#include <vector>

#include "envs/classic/cartpole.h"
#include "envs/classic/deep_sea.h"
#include "envs/classic/mountain_car_continuous.h"
#include "envs/classic/pendulum.h"
#include "xplore/params.h"
#include "xplore/plugin.h"

extern "C" const xplore::PluginDescriptor* xplore_plugin_descriptor();

namespace xplore::classic {
namespace {

// runs one step with a one-float action
StepResult step_with(Env& env, float a, std::vector<float>& obs) {
  const float action[1] = {a};
  return env.step(action, obs);
}

// ---- Pendulum ----

TEST(Pendulum, OneStepMatchesGymFormula) {
  Pendulum env({});
  std::vector<float> obs(3);
  env.reset(1, obs);
  env.set_state(0.3, -0.5);
  const StepResult r = step_with(env, 1.5f, obs);

  // hand-computed from Gym's Pendulum-v1 with g = 10, m = l = 1, dt = 0.05
  const double expected_cost = 0.3 * 0.3 + 0.1 * 0.25 + 0.001 * 1.5 * 1.5;
  const double new_thdot = -0.5 + (3.0 * 10.0 / 2.0 * std::sin(0.3) + 3.0 * 1.5) * 0.05;
  const double new_th = 0.3 + new_thdot * 0.05;
  EXPECT_NEAR(r.reward, -expected_cost, 1e-6);
  EXPECT_NEAR(env.theta_dot(), new_thdot, 1e-12);
  EXPECT_NEAR(env.theta(), new_th, 1e-12);
  EXPECT_NEAR(obs[0], std::cos(new_th), 1e-6);
  EXPECT_NEAR(obs[1], std::sin(new_th), 1e-6);
  EXPECT_NEAR(obs[2], new_thdot, 1e-6);
  EXPECT_FALSE(r.terminated);
  EXPECT_FALSE(r.truncated);
  EXPECT_TRUE(std::isnan(r.is_success));
}

TEST(Pendulum, TorqueIsClippedToTwo) {
  Pendulum a({}), b({});
  std::vector<float> oa(3), ob(3);
  a.reset(3, oa);
  b.reset(3, ob);
  const StepResult ra = step_with(a, 5.0f, oa);
  const StepResult rb = step_with(b, 2.0f, ob);
  EXPECT_EQ(oa, ob);
  EXPECT_EQ(ra.reward, rb.reward);  // the cost uses the clipped torque too
}

TEST(Pendulum, SpeedIsClippedToEight) {
  Pendulum env({});
  std::vector<float> obs(3);
  env.reset(0, obs);
  env.set_state(std::numbers::pi / 2, 7.9);
  step_with(env, 2.0f, obs);
  EXPECT_DOUBLE_EQ(env.theta_dot(), 8.0);
  EXPECT_FLOAT_EQ(obs[2], 8.0f);
  EXPECT_NEAR(env.theta(), std::numbers::pi / 2 + 8.0 * 0.05, 1e-12);
}

TEST(Pendulum, AngleNormalizationWrapsLikePython) {
  EXPECT_NEAR(Pendulum::normalize_angle(0.1), 0.1, 1e-12);
  EXPECT_NEAR(Pendulum::normalize_angle(1.5 * std::numbers::pi), -0.5 * std::numbers::pi, 1e-12);
  EXPECT_NEAR(Pendulum::normalize_angle(-1.5 * std::numbers::pi), 0.5 * std::numbers::pi, 1e-12);
  EXPECT_NEAR(Pendulum::normalize_angle(std::numbers::pi), -std::numbers::pi, 1e-12);
  EXPECT_NEAR(Pendulum::normalize_angle(-std::numbers::pi), -std::numbers::pi, 1e-12);
  EXPECT_NEAR(Pendulum::normalize_angle(7.0), 7.0 - 2.0 * std::numbers::pi, 1e-12);
}

TEST(Pendulum, RewardUsesTheWrappedAngle) {
  Pendulum a({}), b({});
  std::vector<float> obs(3);
  a.reset(0, obs);
  b.reset(0, obs);
  a.set_state(0.2, 0.0);
  b.set_state(0.2 + 4.0 * std::numbers::pi, 0.0);
  EXPECT_NEAR(step_with(a, 0.0f, obs).reward, step_with(b, 0.0f, obs).reward, 1e-6);
  EXPECT_NEAR(step_with(a, 0.0f, obs).reward, -(0.2 * 0.2), 1e-2);
}

TEST(Pendulum, UprightAtRestCostsNothing) {
  Pendulum env({});
  std::vector<float> obs(3);
  env.reset(0, obs);
  env.set_state(0.0, 0.0);
  const StepResult r = step_with(env, 0.0f, obs);
  EXPECT_EQ(r.reward, 0.0f);
  EXPECT_FLOAT_EQ(obs[0], 1.0f);
  EXPECT_FLOAT_EQ(obs[2], 0.0f);
}

TEST(Pendulum, StartStateInsideGymRanges) {
  Pendulum env({});
  std::vector<float> obs(3);
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    env.reset(seed, obs);
    EXPECT_GE(env.theta(), -std::numbers::pi);
    EXPECT_LT(env.theta(), std::numbers::pi);
    EXPECT_GE(env.theta_dot(), -1.0);
    EXPECT_LT(env.theta_dot(), 1.0);
    EXPECT_TRUE(env.spec().observation.contains(obs));
  }
}

TEST(Pendulum, TruncatesAtTwoHundredSteps) {
  Pendulum env({});
  std::vector<float> obs(3);
  env.reset(5, obs);
  EXPECT_EQ(env.spec().max_episode_steps, 200);
  for (int t = 1; t < 200; ++t) ASSERT_FALSE(step_with(env, 0.0f, obs).truncated) << "step " << t;
  const StepResult last = step_with(env, 0.0f, obs);
  EXPECT_TRUE(last.truncated);
  EXPECT_FALSE(last.terminated);
  EXPECT_THROW(step_with(env, 0.0f, obs), EnvUsageError);
  env.reset(std::nullopt, obs);
  EXPECT_NO_THROW(step_with(env, 0.0f, obs));
}

TEST(Pendulum, SeedsAreReproducibleAndNoSeedContinues) {
  Pendulum env({});
  std::vector<float> first(3), again(3), other(3), next(3);
  env.reset(42, first);
  env.reset(42, again);
  EXPECT_EQ(first, again);
  env.reset(43, other);
  EXPECT_NE(first, other);
  env.reset(42, first);
  env.reset(std::nullopt, next);
  EXPECT_NE(first, next);  // the stream went on instead of restarting
}

TEST(Pendulum, ProtocolErrors) {
  Pendulum env({});
  std::vector<float> obs(3);
  EXPECT_THROW(step_with(env, 0.0f, obs), EnvUsageError);
  env.reset(0, obs);
  const float two[2] = {0.0f, 0.0f};
  try {
    env.step(two, obs);
    FAIL() << "a two-float action was accepted";
  } catch (const EnvUsageError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("expected 1"), std::string::npos) << msg;
    EXPECT_NE(msg.find("found 2"), std::string::npos) << msg;
  }
  EXPECT_THROW(step_with(env, std::nanf(""), obs), EnvUsageError);
}

TEST(Pendulum, ParametersReachTheConfig) {
  Params given;
  given.set("g", 9.81);
  given.set("max_episode_steps", std::int64_t{50});
  const Pendulum::Config c = Pendulum::config_from(apply_schema(Pendulum::schema(), given));
  EXPECT_DOUBLE_EQ(c.gravity, 9.81);
  EXPECT_EQ(c.max_episode_steps, 50);
  const Pendulum::Config d = Pendulum::config_from(apply_schema(Pendulum::schema(), Params{}));
  EXPECT_DOUBLE_EQ(d.gravity, 10.0);
  EXPECT_EQ(d.max_episode_steps, 200);
}

// ---- MountainCarContinuous ----

TEST(MountainCar, OneStepMatchesGymFormula) {
  MountainCarContinuous env({});
  std::vector<float> obs(2);
  env.reset(0, obs);
  env.set_state(-0.5, 0.01);
  const StepResult r = step_with(env, 0.5f, obs);
  // Gymnasium's arithmetic under NumPy 2 (mountain_car_continuous.cc): the force term in
  // float32, the first step's sums in double, the state stored as float32
  const float term = 0.5f * 0.0015f - static_cast<float>(0.0025 * std::cos(3.0 * -0.5));
  const double v = 0.01 + static_cast<double>(term);
  const double p = -0.5 + v;
  EXPECT_EQ(env.velocity(), static_cast<double>(static_cast<float>(v)));
  EXPECT_EQ(env.position(), static_cast<double>(static_cast<float>(p)));
  EXPECT_NEAR(r.reward, -0.1 * 0.25, 1e-7);
  EXPECT_FALSE(r.terminated);
  EXPECT_EQ(r.is_success, 0.0f);
}

TEST(MountainCar, BangBangReachesTheGoal) {
  MountainCarContinuous env({});
  std::vector<float> obs(2);
  env.reset(7, obs);
  double total = 0.0;
  StepResult r;
  int steps = 0;
  do {
    // push in the direction of motion (right when at rest)
    r = step_with(env, obs[1] >= 0.0f ? 1.0f : -1.0f, obs);
    total += r.reward;
    ++steps;
  } while (!r.terminated && !r.truncated);
  EXPECT_TRUE(r.terminated);
  EXPECT_FALSE(r.truncated);
  EXPECT_LT(steps, 300);
  EXPECT_NEAR(r.reward, 100.0 - 0.1, 1e-4);
  EXPECT_EQ(r.is_success, 1.0f);
  EXPECT_GE(obs[0], 0.45f);
  // full throttle every step costs 0.1 per step on top of the +100
  EXPECT_NEAR(total, 100.0 - 0.1 * steps, 1e-3);
  EXPECT_THROW(step_with(env, 0.0f, obs), EnvUsageError);
}

TEST(MountainCar, DoingNothingTruncatesAt999WithoutSuccess) {
  MountainCarContinuous env({});
  std::vector<float> obs(2);
  env.reset(1, obs);
  for (int t = 1; t < 999; ++t) {
    const StepResult r = step_with(env, 0.0f, obs);
    ASSERT_FALSE(r.terminated || r.truncated) << "step " << t;
    ASSERT_EQ(r.reward, 0.0f);
  }
  const StepResult last = step_with(env, 0.0f, obs);
  EXPECT_TRUE(last.truncated);
  EXPECT_FALSE(last.terminated);
  EXPECT_EQ(last.is_success, 0.0f);
}

TEST(MountainCar, LeftWallStopsTheCar) {
  MountainCarContinuous env({});
  std::vector<float> obs(2);
  env.reset(0, obs);
  env.set_state(-1.19, -0.05);
  step_with(env, -1.0f, obs);
  EXPECT_EQ(env.position(), static_cast<double>(-1.2f));  // the state is float32, as Gymnasium's
  EXPECT_DOUBLE_EQ(env.velocity(), 0.0);
  EXPECT_TRUE(env.spec().observation.contains(obs));
}

TEST(MountainCar, ForceIsClippedButTheCostIsNot) {
  MountainCarContinuous a({}), b({});
  std::vector<float> oa(2), ob(2);
  a.reset(2, oa);
  b.reset(2, ob);
  const StepResult ra = step_with(a, 2.0f, oa);
  const StepResult rb = step_with(b, 1.0f, ob);
  // the same force; Gymnasium computes a clipped one in double and an unclipped float32
  // action in float32, so the two states may differ in the last bit of float32
  EXPECT_NEAR(oa[0], ob[0], 1e-6);
  EXPECT_NEAR(oa[1], ob[1], 1e-7);
  EXPECT_NEAR(ra.reward, -0.4, 1e-6);  // Gym squares the action as given
  EXPECT_NEAR(rb.reward, -0.1, 1e-6);
}

TEST(MountainCar, StartStateInsideGymRanges) {
  MountainCarContinuous env({});
  std::vector<float> obs(2);
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    env.reset(seed, obs);
    EXPECT_GE(env.position(), -0.6);
    EXPECT_LT(env.position(), -0.4);
    EXPECT_EQ(env.velocity(), 0.0);
  }
  EXPECT_EQ(env.spec().observation.low(), (std::vector<float>{-1.2f, -0.07f}));
  EXPECT_EQ(env.spec().observation.high(), (std::vector<float>{0.6f, 0.07f}));
}

// ---- CartPole ----

// Gym's CartPole-v1 step, written out again for the tests: returns (x, x_dot, theta, theta_dot).
std::vector<double> gym_cartpole_step(std::vector<double> s, int action) {
  const double force = action == 1 ? 10.0 : -10.0;
  const double c = std::cos(s[2]), sn = std::sin(s[2]);
  const double temp = (force + 0.05 * s[3] * s[3] * sn) / 1.1;
  const double theta_acc = (9.8 * sn - c * temp) / (0.5 * (4.0 / 3.0 - 0.1 * c * c / 1.1));
  const double x_acc = temp - 0.05 * theta_acc * c / 1.1;
  return {s[0] + 0.02 * s[1], s[1] + 0.02 * x_acc, s[2] + 0.02 * s[3], s[3] + 0.02 * theta_acc};
}

// a linear state-feedback controller that keeps the pole up for the whole episode
float balancing_action(const std::vector<float>& obs) {
  return 0.1f * obs[0] + 0.5f * obs[1] + 10.0f * obs[2] + 2.0f * obs[3] > 0.0f ? 1.0f : 0.0f;
}

TEST(CartPole, OneStepMatchesGymFormula) {
  CartPole env({});
  std::vector<float> obs(4);
  env.reset(0, obs);
  for (int action : {0, 1}) {
    env.reset(0, obs);
    env.set_state(0.1, -0.3, 0.05, 0.4);
    const StepResult r = step_with(env, static_cast<float>(action), obs);
    const auto expected = gym_cartpole_step({0.1, -0.3, 0.05, 0.4}, action);
    EXPECT_NEAR(env.x(), expected[0], 1e-14) << "action " << action;
    EXPECT_NEAR(env.x_dot(), expected[1], 1e-14) << "action " << action;
    EXPECT_NEAR(env.theta(), expected[2], 1e-14) << "action " << action;
    EXPECT_NEAR(env.theta_dot(), expected[3], 1e-14) << "action " << action;
    for (int i = 0; i < 4; ++i) EXPECT_FLOAT_EQ(obs[i], static_cast<float>(expected[i]));
    EXPECT_EQ(r.reward, 1.0f);
    EXPECT_FALSE(r.terminated);
    EXPECT_FALSE(r.truncated);
    EXPECT_TRUE(std::isnan(r.is_success));
  }
}

TEST(CartPole, EulerMovesPositionsWithTheOldVelocities) {
  CartPole env({});
  std::vector<float> obs(4);
  env.reset(0, obs);
  env.set_state(0.0, 1.0, 0.0, -0.5);
  step_with(env, 1.0f, obs);
  EXPECT_DOUBLE_EQ(env.x(), 0.02);
  EXPECT_DOUBLE_EQ(env.theta(), -0.01);
}

TEST(CartPole, PushesAreMirrorImages) {
  CartPole a({}), b({});
  std::vector<float> oa(4), ob(4);
  a.reset(0, oa);
  b.reset(0, ob);
  a.set_state(0.2, 0.1, -0.03, 0.2);
  b.set_state(-0.2, -0.1, 0.03, -0.2);
  step_with(a, 1.0f, oa);
  step_with(b, 0.0f, ob);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(oa[i], -ob[i], 1e-7) << "component " << i;
}

TEST(CartPole, TerminatesPastTwelveDegrees) {
  const double limit = 12.0 * 2.0 * std::numbers::pi / 360.0;
  EXPECT_DOUBLE_EQ(CartPole::kThetaThreshold, limit);
  for (double sign : {1.0, -1.0}) {
    CartPole env({});
    std::vector<float> obs(4);
    env.reset(0, obs);
    // theta moves by 0.02 * theta_dot = 0.002 rad, from just inside to just outside
    env.set_state(0.0, 0.0, sign * (limit - 0.001), sign * 0.1);
    const StepResult r = step_with(env, 0.0f, obs);
    EXPECT_TRUE(r.terminated) << "sign " << sign;
    EXPECT_FALSE(r.truncated);
    EXPECT_EQ(r.reward, 1.0f);  // the ending step still pays, as in Gym
    EXPECT_THROW(step_with(env, 0.0f, obs), EnvUsageError);
  }
  CartPole inside({});
  std::vector<float> obs(4);
  inside.reset(0, obs);
  inside.set_state(0.0, 0.0, limit - 0.003, 0.1);
  EXPECT_FALSE(step_with(inside, 0.0f, obs).terminated);
}

TEST(CartPole, TerminatesOffTheTrack) {
  for (double sign : {1.0, -1.0}) {
    CartPole env({});
    std::vector<float> obs(4);
    env.reset(0, obs);
    env.set_state(sign * 2.39, sign * 1.0, 0.0, 0.0);  // x moves by 0.02 to +-2.41
    const StepResult r = step_with(env, 1.0f, obs);
    EXPECT_TRUE(r.terminated) << "sign " << sign;
    EXPECT_NEAR(obs[0], sign * 2.41, 1e-6);
    EXPECT_TRUE(env.spec().observation.contains(obs));
  }
}

TEST(CartPole, BalancingControllerIsTruncatedAt500) {
  CartPole env({});
  EXPECT_EQ(env.spec().max_episode_steps, 500);
  std::vector<float> obs(4);
  env.reset(3, obs);
  double total = 0.0;
  for (int t = 1; t < 500; ++t) {
    const StepResult r = step_with(env, balancing_action(obs), obs);
    ASSERT_FALSE(r.terminated || r.truncated) << "step " << t;
    total += r.reward;
  }
  const StepResult last = step_with(env, balancing_action(obs), obs);
  EXPECT_TRUE(last.truncated);
  EXPECT_FALSE(last.terminated);
  EXPECT_EQ(total + last.reward, 500.0);  // CartPole-v1's best return
  EXPECT_THROW(step_with(env, 0.0f, obs), EnvUsageError);
}

TEST(CartPole, RandomPolicyFallsQuickly) {
  CartPole env({});
  std::vector<float> obs(4);
  Rng rng(5);
  double steps = 0;
  const int episodes = 200;
  env.reset(1, obs);
  for (int e = 0; e < episodes; ++e) {
    if (e) env.reset(std::nullopt, obs);
    StepResult r;
    do {
      r = step_with(env, static_cast<float>(rng.integer(2)), obs);
      ++steps;
    } while (!r.terminated && !r.truncated);
    EXPECT_TRUE(r.terminated);
  }
  // a random policy lasts about 22 steps on average
  EXPECT_GT(steps / episodes, 15.0);
  EXPECT_LT(steps / episodes, 30.0);
}

TEST(CartPole, StartStateInsideGymRanges) {
  CartPole env({});
  std::vector<float> obs(4);
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    env.reset(seed, obs);
    for (double v : {env.x(), env.x_dot(), env.theta(), env.theta_dot()}) {
      EXPECT_GE(v, -0.05);
      EXPECT_LT(v, 0.05);
    }
    EXPECT_TRUE(env.spec().observation.contains(obs));
  }
  const float big = std::numeric_limits<float>::max();
  const auto theta_bound = static_cast<float>(2.0 * CartPole::kThetaThreshold);
  EXPECT_EQ(env.spec().observation.low(), (std::vector<float>{-4.8f, -big, -theta_bound, -big}));
  EXPECT_EQ(env.spec().observation.high(), (std::vector<float>{4.8f, big, theta_bound, big}));
  EXPECT_TRUE(env.spec().action.is_discrete());
  EXPECT_EQ(env.spec().action.n(), 2);
}

TEST(CartPole, SeedsAreReproducibleAndNoSeedContinues) {
  CartPole env({});
  std::vector<float> first(4), again(4), other(4), next(4);
  env.reset(42, first);
  env.reset(42, again);
  EXPECT_EQ(first, again);
  env.reset(43, other);
  EXPECT_NE(first, other);
  env.reset(42, first);
  env.reset(std::nullopt, next);
  EXPECT_NE(first, next);
}

TEST(CartPole, ProtocolErrors) {
  CartPole env({});
  std::vector<float> obs(4);
  EXPECT_THROW(step_with(env, 0.0f, obs), EnvUsageError);
  env.reset(0, obs);
  for (float bad : {0.5f, 2.0f, -1.0f, std::nanf("")}) EXPECT_THROW(step_with(env, bad, obs), EnvUsageError) << bad;
  const float two[2] = {0.0f, 1.0f};
  try {
    env.step(two, obs);
    FAIL() << "a two-float action was accepted";
  } catch (const EnvUsageError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("expected 1"), std::string::npos) << msg;
    EXPECT_NE(msg.find("found 2"), std::string::npos) << msg;
  }
  std::vector<float> short_obs(3);
  EXPECT_THROW(step_with(env, 1.0f, short_obs), EnvUsageError);
  EXPECT_NO_THROW(step_with(env, 1.0f, obs));
}

TEST(CartPole, ParametersReachTheConfig) {
  Params given;
  given.set("max_episode_steps", std::int64_t{200});
  const CartPole::Config c = CartPole::config_from(apply_schema(CartPole::schema(), given));
  EXPECT_EQ(c.max_episode_steps, 200);
  EXPECT_EQ(CartPole(c).spec().max_episode_steps, 200);
  EXPECT_EQ(CartPole::config_from(apply_schema(CartPole::schema(), Params{})).max_episode_steps, 500);
  Params zero;
  zero.set("max_episode_steps", std::int64_t{0});
  EXPECT_THROW(apply_schema(CartPole::schema(), zero), ParamError);
}

// ---- DeepSea ----

TEST(DeepSea, AllRightPathEarnsTheTreasure) {
  const int n = 10;
  DeepSea env({.size = n, .mapping_seed = 3});
  std::vector<float> obs(n * n);
  env.reset(0, obs);
  EXPECT_EQ(obs[0], 1.0f);
  double total = 0.0;
  for (int t = 0; t < n; ++t) {
    ASSERT_EQ(env.row(), t);
    ASSERT_EQ(env.column(), t == 0 ? 0 : std::min(t, n - 1));
    const StepResult r = step_with(env, static_cast<float>(env.right_action(env.row(), env.column())), obs);
    total += r.reward;
    if (t < n - 1) {
      ASSERT_FALSE(r.terminated);
      ASSERT_NEAR(r.reward, -0.01 / n, 1e-9);
      // one-hot of the new cell
      ASSERT_EQ(obs[(t + 1) * n + std::min(t + 1, n - 1)], 1.0f);
      double sum = 0;
      for (float x : obs) sum += x;
      ASSERT_EQ(sum, 1.0);
    } else {
      EXPECT_TRUE(r.terminated);
      EXPECT_FALSE(r.truncated);
      EXPECT_NEAR(r.reward, 1.0 - 0.01 / n, 1e-6);
      EXPECT_EQ(r.is_success, 1.0f);
      for (float x : obs) ASSERT_EQ(x, 0.0f);  // bsuite's null observation past the bottom
    }
  }
  EXPECT_NEAR(total, 0.99, 1e-5);
  EXPECT_THROW(step_with(env, 0.0f, obs), EnvUsageError);
}

TEST(DeepSea, AllLeftPathEarnsNothing) {
  const int n = 8;
  DeepSea env({.size = n, .mapping_seed = 11});
  std::vector<float> obs(n * n);
  env.reset(0, obs);
  StepResult r;
  double total = 0.0;
  for (int t = 0; t < n; ++t) {
    r = step_with(env, static_cast<float>(1 - env.right_action(env.row(), env.column())), obs);
    total += r.reward;
    EXPECT_EQ(env.column(), 0);
  }
  EXPECT_TRUE(r.terminated);
  EXPECT_EQ(r.is_success, 0.0f);
  EXPECT_EQ(total, 0.0);
}

TEST(DeepSea, OneWrongStepLosesTheTreasure) {
  const int n = 6;
  DeepSea env({.size = n, .mapping_seed = 5});
  std::vector<float> obs(n * n);
  env.reset(0, obs);
  StepResult r;
  for (int t = 0; t < n; ++t) {
    const int right = env.right_action(env.row(), env.column());
    r = step_with(env, static_cast<float>(t == 2 ? 1 - right : right), obs);
  }
  EXPECT_TRUE(r.terminated);
  EXPECT_EQ(r.is_success, 0.0f);
  EXPECT_LT(r.reward, 0.0f);
}

TEST(DeepSea, MappingIsFixedBySeedNotByReset) {
  const int n = 20;
  DeepSea a({.size = n, .mapping_seed = 1});
  DeepSea b({.size = n, .mapping_seed = 1});
  DeepSea c({.size = n, .mapping_seed = 2});
  std::vector<float> obs(n * n);
  a.reset(123, obs);
  b.reset(999, obs);
  std::vector<int> ma, mb, mc;
  for (int col = 0; col < n; ++col) {
    ma.push_back(a.right_action(0, col));
    mb.push_back(b.right_action(0, col));
    mc.push_back(c.right_action(0, col));
    for (int row = 1; row < n; ++row) ASSERT_EQ(a.right_action(row, col), ma.back());  // per column
  }
  EXPECT_EQ(ma, mb);
  EXPECT_NE(ma, mc);
  EXPECT_EQ(std::set<int>(ma.begin(), ma.end()).size(), 2u);  // both meanings occur
}

TEST(DeepSea, CellAndFixedMappings) {
  const int n = 12;
  DeepSea cell({.size = n, .mapping_seed = 4, .mapping = DeepSea::Mapping::cell});
  bool varies_down_a_column = false;
  for (int col = 0; col < n; ++col)
    for (int row = 1; row < n; ++row) varies_down_a_column |= cell.right_action(row, col) != cell.right_action(0, col);
  EXPECT_TRUE(varies_down_a_column);
  DeepSea fixed({.size = n, .mapping = DeepSea::Mapping::fixed});
  for (int col = 0; col < n; ++col) EXPECT_EQ(fixed.right_action(3, col), 1);
}

TEST(DeepSea, RejectsActionsOutsideDiscreteTwo) {
  DeepSea env({.size = 4});
  std::vector<float> obs(16);
  env.reset(0, obs);
  EXPECT_THROW(step_with(env, 0.5f, obs), EnvUsageError);
  EXPECT_THROW(step_with(env, 2.0f, obs), EnvUsageError);
  EXPECT_THROW(step_with(env, -1.0f, obs), EnvUsageError);
  EXPECT_NO_THROW(step_with(env, 1.0f, obs));
}

TEST(DeepSea, SpecFollowsSize) {
  Params given;
  given.set("size", std::int64_t{7});
  given.set("action_mapping", std::string("cell"));
  const DeepSea::Config c = DeepSea::config_from(apply_schema(DeepSea::schema(), given));
  DeepSea env(c);
  EXPECT_EQ(env.spec().observation.dim(), 49u);
  EXPECT_TRUE(env.spec().action.is_discrete());
  EXPECT_EQ(env.spec().action.n(), 2);
  EXPECT_EQ(env.spec().max_episode_steps, 7);
  Params too_big;
  too_big.set("size", std::int64_t{65});
  EXPECT_THROW(apply_schema(DeepSea::schema(), too_big), ParamError);
}

// returns of `episodes` all-right episodes after reset(seed)
std::vector<float> all_right_returns(DeepSea& env, std::uint64_t seed, int episodes) {
  std::vector<float> obs(env.size() * env.size()), returns;
  for (int e = 0; e < episodes; ++e) {
    if (e == 0) env.reset(seed, obs);
    else env.reset(std::nullopt, obs);
    float total = 0.0f;
    StepResult r;
    do {
      r = step_with(env, static_cast<float>(env.right_action(env.row(), env.column())), obs);
      total += r.reward;
    } while (!r.terminated);
    returns.push_back(total);
  }
  return returns;
}

TEST(DeepSea, StochasticVariantDependsOnTheSeedOnly) {
  DeepSea env({.size = 6, .mapping_seed = 2, .deterministic = false});
  const auto a = all_right_returns(env, 10, 30);
  const auto b = all_right_returns(env, 10, 30);
  const auto c = all_right_returns(env, 11, 30);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  // the deterministic task ignores the seed
  DeepSea det({.size = 6, .mapping_seed = 2});
  EXPECT_EQ(all_right_returns(det, 10, 3), all_right_returns(det, 11, 3));
  // and says so in its spec, while the stochastic one does not
  EXPECT_FALSE(det.spec().seed_sensitive);
  EXPECT_TRUE(env.spec().seed_sensitive);
  EXPECT_TRUE(Pendulum({}).spec().seed_sensitive);
}

// ---- registration ----

TEST(ClassicPlugin, RegistersFourWorkingEnvs) {
  const PluginDescriptor* d = xplore_plugin_descriptor();
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(d->abi_version, kAbiVersion);
  EXPECT_STREQ(d->plugin_name, "classic");
  const ComponentRegistry* reg = d->components();
  std::set<std::string> ids;
  for (const ComponentEntry& e : reg->entries()) {
    ids.insert(e.id);
    ASSERT_EQ(e.kind, ComponentKind::env);
    auto env = e.make_env(apply_schema(e.schema, Params{}), EnvContext{"test"});
    ASSERT_EQ(env->spec().observation.validate(), "") << e.id;
    ASSERT_EQ(env->spec().action.validate(), "") << e.id;
    std::vector<float> obs(env->spec().observation.dim());
    env->reset(0, obs);
    EXPECT_TRUE(env->spec().observation.contains(obs)) << e.id;
  }
  EXPECT_EQ(ids, (std::set<std::string>{"classic/Pendulum-v1", "classic/MountainCarContinuous-v0", "classic/CartPole-v1",
                                        "classic/DeepSea-v0"}));
}

}  // namespace
}  // namespace xplore::classic
