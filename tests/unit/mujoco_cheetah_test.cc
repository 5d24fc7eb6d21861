// SPDX-License-Identifier: MIT
// Physics checks of the cheetah tasks: the model's figures, zero action, a scripted gait,
// the sparse rewards switching exactly at their thresholds, VIME's timing (frame skip 1,
// the centre of mass observed and rewarded), and a saved state resuming bit for bit.
#include <gtest/gtest.h>

#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <numbers>
#include <vector>

#include "envs/mujoco/cheetah_rewards.h"
#include "envs/mujoco/half_cheetah.h"
#include "xplore/archive.h"
#include "xplore/rng.h"

namespace xplore::mujoco {
namespace {

// the models in the source tree (these tests link the plugin's sources, not its .so)
std::string source_model_dir() {
  return (std::filesystem::path(__FILE__).parent_path() / "../../plugins/envs/mujoco/models").lexically_normal();
}

HalfCheetah make_env(CheetahTask task, int max_episode_steps = 1000, CheetahTiming timing = CheetahTiming::gym) {
  HalfCheetah::Config c;
  c.task = task;
  c.timing = timing;
  c.max_episode_steps = max_episode_steps;
  c.model_dir = source_model_dir();
  return HalfCheetah(c);
}

// an open-loop gait: every joint follows a sine of one period with its own phase
// (found by a small random search; it runs forward without flipping)
void gait(int t, std::vector<float>& action) {
  constexpr double period = 13.79;
  constexpr double phase[6] = {3.037, 2.916, 2.264, 5.119, 4.006, 2.215};
  for (int j = 0; j < 6; ++j) action[j] = static_cast<float>(std::sin(2 * std::numbers::pi * t / period + phase[j]));
}

TEST(HalfCheetahModel, FiguresMatchGym) {
  HalfCheetah env = make_env(CheetahTask::run);
  const mjModel* m = env.model();
  EXPECT_EQ(m->nq, 9);
  EXPECT_EQ(m->nv, 9);
  EXPECT_EQ(m->nu, 6);
  EXPECT_DOUBLE_EQ(m->opt.timestep, 0.01);
  EXPECT_DOUBLE_EQ(env.dt(), 0.05);
  double total = 0;
  for (int b = 1; b < m->nbody; ++b) total += m->body_mass[b];
  EXPECT_NEAR(total, 14.0, 1e-9);
  // capsule-volume masses (REFERENCE.md section 4)
  EXPECT_NEAR(m->body_mass[mj_name2id(m, mjOBJ_BODY, "torso")], 6.25, 0.01);
  EXPECT_NEAR(m->body_mass[mj_name2id(m, mjOBJ_BODY, "bthigh")], 1.54, 0.01);
  EXPECT_NEAR(m->body_mass[mj_name2id(m, mjOBJ_BODY, "ffoot")], 0.88, 0.01);
  EXPECT_EQ(env.spec().observation.dim(), 17u);
  EXPECT_EQ(env.spec().action.dim(), 6u);
  EXPECT_EQ(env.spec().max_episode_steps, 1000);
}

TEST(HalfCheetah, ZeroActionStaysUprightNearTheOrigin) {
  HalfCheetah env = make_env(CheetahTask::run);
  std::vector<float> obs(17), zero(6, 0.0f);
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    env.reset(seed, obs);
    const double start = env.x();
    double ret = 0;
    for (int t = 0; t < 1000; ++t) ret += env.step(zero, obs).reward;
    EXPECT_LT(std::abs(env.x()), 0.5) << "seed " << seed;
    EXPECT_LT(std::abs(env.data()->qpos[2]), 0.5) << "pitch, seed " << seed;  // rooty
    EXPECT_GT(env.data()->xpos[3 * 1 + 2], 0.4) << "torso height, seed " << seed;
    // with no control cost the rewards sum to the displacement over dt
    EXPECT_NEAR(ret, (env.x() - start) / env.dt(), 1e-3);
  }
}

TEST(HalfCheetah, RewardIsForwardVelocityMinusControlCost) {
  HalfCheetah env = make_env(CheetahTask::run);
  std::vector<float> obs(17), action(6);
  env.reset(4, obs);
  for (int t = 0; t < 50; ++t) {
    gait(t, action);
    const double before = env.x();
    const StepResult r = env.step(action, obs);
    double cost = 0;
    for (float a : action) cost += 0.1 * a * a;
    EXPECT_NEAR(r.reward, (env.x() - before) / 0.05 - cost, 1e-4);
    EXPECT_FALSE(r.terminated);
    EXPECT_TRUE(std::isnan(r.is_success));
  }
  // the observation is qpos[1:] then qvel
  EXPECT_FLOAT_EQ(obs[0], static_cast<float>(env.data()->qpos[1]));
  EXPECT_FLOAT_EQ(obs[8], static_cast<float>(env.data()->qvel[0]));
}

TEST(SparseHalfCheetah, ScriptedGaitPassesFiveAndRewardSwitchesThere) {
  HalfCheetah env = make_env(CheetahTask::sparse, 500);
  std::vector<float> obs(17), action(6);
  env.reset(1, obs);
  bool passed = false;
  for (int t = 0; t < 500; ++t) {
    gait(t, action);
    const StepResult r = env.step(action, obs);
    // the reward reads the torso's x (rootx) after the step
    EXPECT_EQ(r.reward, env.x() > 5.0 ? 1.0f : 0.0f) << "step " << t << ", x " << env.x();
    passed = passed || env.x() > 5.0;
    if (r.truncated) break;
  }
  EXPECT_TRUE(passed) << "the gait ended at x = " << env.x();
  // exactly at the threshold: x = 5 gives 0, the next double up gives 1
  EXPECT_EQ(sparse_reward(5.0, 5.0, false), 0.0);
  EXPECT_EQ(sparse_reward(std::nextafter(5.0, 10.0), 5.0, false), 1.0);
  EXPECT_EQ(sparse_reward(-6.0, 5.0, false), 0.0);
  EXPECT_EQ(sparse_reward(-6.0, 5.0, true), 1.0);
}

TEST(SparseHalfCheetah, DefaultsAndStateAtTheThreshold) {
  HalfCheetah env = make_env(CheetahTask::sparse, 500);
  EXPECT_EQ(env.spec().max_episode_steps, 500);
  std::vector<float> obs(17), zero(6, 0.0f);
  env.reset(0, obs);
  // a standing cheetah placed just beyond and just short of x = 5
  std::vector<double> qpos(env.data()->qpos, env.data()->qpos + 9), qvel(9, 0.0);
  qpos[0] = 5.01;
  env.set_state(qpos, qvel);
  EXPECT_EQ(env.step(zero, obs).reward, 1.0f);
  qpos[0] = 4.99;
  env.set_state(qpos, qvel);
  EXPECT_EQ(env.step(zero, obs).reward, 0.0f);
}

TEST(LocalMaxEscape, RewardBands) {
  EXPECT_EQ(local_max_escape_reward(0.0), 0.0);
  EXPECT_EQ(local_max_escape_reward(1.0), 0.0);
  EXPECT_EQ(local_max_escape_reward(-1.0), 0.0);
  EXPECT_EQ(local_max_escape_reward(std::nextafter(1.0, 2.0)), -1.0);
  EXPECT_EQ(local_max_escape_reward(-3.0), -1.0);
  EXPECT_EQ(local_max_escape_reward(std::nextafter(5.0, 0.0)), -1.0);
  EXPECT_EQ(local_max_escape_reward(5.0), 100.0);
  EXPECT_EQ(local_max_escape_reward(40.0), 100.0);

  // through the env: placed in each band, one zero-action step gives that band's reward
  HalfCheetah env = make_env(CheetahTask::local_max_escape, 500);
  std::vector<float> obs(17), zero(6, 0.0f);
  env.reset(0, obs);
  std::vector<double> qpos(env.data()->qpos, env.data()->qpos + 9), qvel(9, 0.0);
  const struct {
    double x;
    float reward;
  } bands[] = {{0.0, 0.0f}, {0.9, 0.0f}, {-2.0, -1.0f}, {3.0, -1.0f}, {5.1, 100.0f}, {9.0, 100.0f}};
  for (const auto& b : bands) {
    qpos[0] = b.x;
    env.set_state(qpos, qvel);
    EXPECT_EQ(env.step(zero, obs).reward, b.reward) << "x = " << b.x;
  }
}

TEST(LocalMaxEscape, ScriptedGaitLeavesTheBandAndEscapes) {
  HalfCheetah env = make_env(CheetahTask::local_max_escape, 500);
  std::vector<float> obs(17), action(6);
  env.reset(1, obs);
  bool saw_minus_one = false, saw_hundred = false;
  for (int t = 0; t < 500; ++t) {
    gait(t, action);
    const StepResult r = env.step(action, obs);
    EXPECT_EQ(r.reward, static_cast<float>(local_max_escape_reward(env.x())));
    saw_minus_one = saw_minus_one || r.reward == -1.0f;
    saw_hundred = saw_hundred || r.reward == 100.0f;
    if (r.truncated) break;
  }
  EXPECT_TRUE(saw_minus_one);
  EXPECT_TRUE(saw_hundred);
}

TEST(HalfCheetah, SameSeedSameRolloutAndProtocol) {
  HalfCheetah a = make_env(CheetahTask::run), b = make_env(CheetahTask::run);
  std::vector<float> oa(17), ob(17), action(6);
  EXPECT_THROW(a.step(action, oa), EnvUsageError);
  a.reset(9, oa);
  b.reset(9, ob);
  EXPECT_EQ(oa, ob);
  for (int t = 0; t < 100; ++t) {
    gait(t, action);
    EXPECT_EQ(a.step(action, oa).reward, b.step(action, ob).reward);
  }
  EXPECT_EQ(oa, ob);
  std::vector<float> wrong(5);
  EXPECT_THROW(a.step(wrong, oa), EnvUsageError);
}

TEST(HalfCheetah, MissingModelFolderIsAParamError) {
  HalfCheetah::Config c;
  c.model_dir = "/nonexistent/folder";
  EXPECT_THROW(HalfCheetah{c}, ParamError);
}

// Takes `steps` random steps from where the env is, resetting without a seed whenever an
// episode ends; returns every observation and step result as raw bits.
std::vector<std::uint32_t> run_recorded(HalfCheetah& env, Rng actions, int steps) {
  std::vector<float> obs(env.spec().observation.dim()), a(6);
  std::vector<std::uint32_t> bits;
  auto put = [&bits](float x) { bits.push_back(std::bit_cast<std::uint32_t>(x)); };
  for (int k = 0; k < steps; ++k) {
    for (float& x : a) x = actions.uniform(-1.0f, 1.0f);
    const StepResult r = env.step(a, obs);
    for (float x : obs) put(x);
    put(r.reward);
    put(r.is_success);
    bits.push_back(r.terminated * 2u + r.truncated);
    if (r.terminated || r.truncated) {
      env.reset(std::nullopt, obs);
      for (float x : obs) put(x);
    }
  }
  return bits;
}

TEST(HalfCheetah, SavedStateResumesBitForBit) {
  const struct {
    CheetahTask task;
    CheetahTiming timing;
  } cases[] = {{CheetahTask::run, CheetahTiming::gym},
               {CheetahTask::sparse, CheetahTiming::gym},
               {CheetahTask::local_max_escape, CheetahTiming::gym},
               {CheetahTask::sparse, CheetahTiming::vime},
               {CheetahTask::local_max_escape, CheetahTiming::vime}};
  for (const auto& [task, timing] : cases) {
    SCOPED_TRACE(HalfCheetah::id(task, timing));
    // k random steps of a 40-step episode, the feet on the ground, then save (VIME's
    // timing: five times the steps, the same time)
    const int scale = HalfCheetah::frame_skip(CheetahTiming::gym) / HalfCheetah::frame_skip(timing);
    const int k = 25 * scale, m = 40 * scale;
    HalfCheetah original = make_env(task, m, timing);
    std::vector<float> obs(original.spec().observation.dim()), a(6);
    original.reset(5, obs);
    Rng before(17);
    for (int t = 0; t < k; ++t) {
      for (float& x : a) x = before.uniform(-1.0f, 1.0f);
      original.step(a, obs);
    }
    EXPECT_GT(original.data()->ncon, 0);
    ArchiveWriter saved;
    ASSERT_TRUE(original.save_state(saved));
    const std::vector<std::uint8_t> bytes = saved.serialize();

    // a fresh env, never reset, given the saved state
    HalfCheetah restored = make_env(task, m, timing);
    restored.load_state(ArchiveReader::parse(bytes));
    EXPECT_EQ(restored.x(), original.x());
    // m more steps of the same actions for both, on past the episode's end into one
    // begun without a seed
    const auto expected = run_recorded(original, Rng(18), m);
    const auto got = run_recorded(restored, Rng(18), m);
    ASSERT_EQ(got.size(), expected.size());
    const auto first = std::mismatch(got.begin(), got.end(), expected.begin());
    EXPECT_TRUE(first.first == got.end()) << "first difference at value " << (first.first - got.begin());
  }
}

TEST(HalfCheetah, LoadStateRejectsAnotherTasksState) {
  HalfCheetah run = make_env(CheetahTask::run);
  std::vector<float> obs(17);
  run.reset(1, obs);
  ArchiveWriter saved;
  run.save_state(saved);
  HalfCheetah sparse = make_env(CheetahTask::sparse);
  EXPECT_THROW(sparse.load_state(ArchiveReader::from(saved)), ArchiveError);
  const std::vector<float> zero(6, 0.0f);
  EXPECT_THROW(sparse.step(zero, obs), EnvUsageError);  // unchanged: still before its first reset
}

// The centre of mass of the whole body from the model's masses and the bodies' own
// centres (xipos), independent of MuJoCo's subtree sums.
std::array<double, 3> centre_of_mass_by_hand(const HalfCheetah& env) {
  const mjModel* m = env.model();
  const mjData* d = env.data();
  std::array<double, 3> c{0, 0, 0};
  double total = 0;
  for (int b = 1; b < m->nbody; ++b) {
    total += m->body_mass[b];
    for (int i = 0; i < 3; ++i) c[i] += m->body_mass[b] * d->xipos[3 * b + i];
  }
  for (double& v : c) v /= total;
  return c;
}

TEST(VimeTiming, FrameSkipOneTwentyFloatsAndTheCentreOfMassObservedAfterEachStep) {
  HalfCheetah env = make_env(CheetahTask::sparse, 500, CheetahTiming::vime);
  EXPECT_STREQ(HalfCheetah::id(CheetahTask::sparse, CheetahTiming::vime), "mujoco/SparseHalfCheetah-v2");
  EXPECT_STREQ(HalfCheetah::id(CheetahTask::local_max_escape, CheetahTiming::vime), "mujoco/LocalMaxEscape-v2");
  EXPECT_DOUBLE_EQ(env.dt(), 0.01);
  EXPECT_EQ(env.spec().observation.dim(), 20u);
  std::vector<float> obs(20), action(6);
  env.reset(3, obs);
  for (int t = 0; t < 200; ++t) {
    gait(t / 5, action);
    env.step(action, obs);
    // the observation's last three floats and x() are the centre of mass for the state
    // after the step, not MuJoCo's value from the start of the last substep
    const auto com = centre_of_mass_by_hand(env);
    for (int i = 0; i < 3; ++i) ASSERT_NEAR(obs[17 + i], com[i], 1e-5) << "step " << t << ", axis " << i;
    ASSERT_NEAR(env.x(), com[0], 1e-9);
    EXPECT_FLOAT_EQ(obs[0], static_cast<float>(env.data()->qpos[1]));
    EXPECT_FLOAT_EQ(obs[8], static_cast<float>(env.data()->qvel[0]));
  }
  // one env step is one physics step of 0.01 s
  EXPECT_NEAR(env.data()->time, 2.0, 1e-9);
}

TEST(VimeTiming, TheSparseRewardsReadTheCentreOfMassNotTheTorso) {
  for (CheetahTask task : {CheetahTask::sparse, CheetahTask::local_max_escape}) {
    HalfCheetah env = make_env(task, 500, CheetahTiming::vime);
    SCOPED_TRACE(HalfCheetah::id(task, CheetahTiming::vime));
    std::vector<float> obs(20), zero(6, 0.0f);
    env.reset(0, obs);
    std::vector<double> qpos(env.data()->qpos, env.data()->qpos + 9), qvel(9, 0.0);
    // the standing body's centre of mass lies behind the torso's origin, so with rootx a
    // little beyond 5 the torso is past the goal and the centre of mass is not
    qpos[0] = 5.0;
    env.set_state(qpos, qvel);
    const double offset = env.torso_x() - centre_of_mass_by_hand(env)[0];
    ASSERT_GT(std::abs(offset), 0.01);
    for (double com_x : {4.99, 5.01, 0.5, -1.5}) {
      qpos[0] = com_x + offset;
      env.set_state(qpos, qvel);
      const StepResult r = env.step(zero, obs);
      const double x = centre_of_mass_by_hand(env)[0];
      EXPECT_NEAR(env.x(), x, 1e-9);
      const double expected = task == CheetahTask::sparse ? sparse_reward(x, 5.0, false) : local_max_escape_reward(x);
      EXPECT_EQ(r.reward, static_cast<float>(expected)) << "centre of mass x " << x << ", torso x " << env.torso_x();
    }
  }
}

TEST(VimeTiming, TheRunTaskHasOnlyGymsTimingAndStatesDoNotCrossTimings) {
  EXPECT_THROW(make_env(CheetahTask::run, 1000, CheetahTiming::vime), std::invalid_argument);
  HalfCheetah gym = make_env(CheetahTask::sparse, 500, CheetahTiming::gym);
  std::vector<float> obs(17);
  gym.reset(1, obs);
  ArchiveWriter saved;
  gym.save_state(saved);
  HalfCheetah vime = make_env(CheetahTask::sparse, 500, CheetahTiming::vime);
  EXPECT_THROW(vime.load_state(ArchiveReader::from(saved)), ArchiveError);
}

}  // namespace
}  // namespace xplore::mujoco
