// SPDX-License-Identifier: MIT
// Checks of the Bullet cheetah tasks: the figures (against MuJoCo's model where the MuJoCo
// plugin is built), zero action, a scripted gait, the sparse rewards at their thresholds,
// determinism, a saved state resuming bit for bit, and cross-engine agreement with the
// MuJoCo tasks under the same action sequences from the same start states.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <vector>

#include "envs/bullet/cheetah.h"
#include "envs/bullet/cheetah_figures.h"
#include "envs/mujoco/cheetah_rewards.h"
#include "xplore/archive.h"
#include "xplore/rng.h"
#ifdef XPLORE_WITH_MUJOCO
#include "envs/mujoco/half_cheetah.h"
#endif

namespace xplore::bullet {
namespace {

BulletCheetah make_env(CheetahTask task, int max_episode_steps = 1000) {
  BulletCheetah::Config c;
  c.task = task;
  c.max_episode_steps = max_episode_steps;
  return BulletCheetah(c);
}

// the open-loop gait of mujoco_cheetah_test.cc: every joint a sine of one period, own phase
void gait(int t, std::vector<float>& action) {
  constexpr double period = 13.79;
  constexpr double phase[6] = {3.037, 2.916, 2.264, 5.119, 4.006, 2.215};
  for (int j = 0; j < 6; ++j) action[j] = static_cast<float>(std::sin(2 * std::numbers::pi * t / period + phase[j]));
}

TEST(BulletCheetahModel, FiguresMatchReference) {
  const auto p = mass_properties();
  double total = 0;
  for (const auto& b : p) total += b.mass;
  EXPECT_NEAR(total, 14.0, 1e-9);
  // REFERENCE.md section 4: torso with head 6.25, bthigh 1.54, bshin 1.59, bfoot 1.10,
  // fthigh 1.44, fshin 1.20, ffoot 0.88
  const double expected[7] = {6.25, 1.54, 1.59, 1.10, 1.44, 1.20, 0.88};
  for (int b = 0; b < 7; ++b) EXPECT_NEAR(p[b].mass, expected[b], 0.01) << "body " << b;
  BulletCheetah env = make_env(CheetahTask::run);
  EXPECT_EQ(env.spec().observation.dim(), 17u);
  EXPECT_EQ(env.spec().action.dim(), 6u);
  EXPECT_EQ(env.spec().max_episode_steps, 1000);
  EXPECT_DOUBLE_EQ(env.dt(), kTimestep * kFrameSkip);
  EXPECT_EQ(make_env(CheetahTask::sparse, 500).spec().max_episode_steps, 500);
}

TEST(BulletCheetah, ZeroActionStaysUprightNearTheOrigin) {
  BulletCheetah env = make_env(CheetahTask::run);
  std::vector<float> obs(17), zero(6, 0.0f);
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    env.reset(seed, obs);
    const double start = env.x();
    double ret = 0;
    for (int t = 0; t < 1000; ++t) ret += env.step(zero, obs).reward;
    EXPECT_LT(std::abs(env.x()), 0.5) << "seed " << seed;
    EXPECT_LT(std::abs(env.qpos()[2]), 0.5) << "pitch, seed " << seed;
    EXPECT_GT(env.torso_height(), 0.4) << "torso height, seed " << seed;
    EXPECT_NEAR(ret, (env.x() - start) / env.dt(), 1e-3);
    for (float v : obs) ASSERT_TRUE(std::isfinite(v));
  }
}

TEST(BulletCheetah, RandomActionsStayFiniteAndBounded) {
  // stability at the MuJoCo timestep: 5 episodes of uniform random actions
  BulletCheetah env = make_env(CheetahTask::run);
  std::vector<float> obs(17), a(6);
  Rng rng(3);
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    env.reset(seed, obs);
    for (int t = 0; t < 1000; ++t) {
      for (float& x : a) x = rng.uniform(-1.0f, 1.0f);
      env.step(a, obs);
      for (float v : obs) ASSERT_TRUE(std::isfinite(v) && std::abs(v) < 100.0f) << "step " << t << ", seed " << seed;
      ASSERT_GT(env.torso_height(), -0.1) << "sank through the floor at step " << t;
    }
  }
}

TEST(BulletCheetah, RewardIsForwardVelocityMinusControlCost) {
  BulletCheetah env = make_env(CheetahTask::run);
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
  EXPECT_FLOAT_EQ(obs[0], static_cast<float>(env.qpos()[1]));
  EXPECT_FLOAT_EQ(obs[8], static_cast<float>(env.qvel()[0]));
  EXPECT_FLOAT_EQ(obs[16], static_cast<float>(env.qvel()[8]));
}

TEST(BulletSparseHalfCheetah, ScriptedGaitPassesFiveAndRewardSwitchesThere) {
  BulletCheetah env = make_env(CheetahTask::sparse, 500);
  std::vector<float> obs(17), action(6);
  env.reset(1, obs);
  bool passed = false;
  for (int t = 0; t < 500; ++t) {
    gait(t, action);
    const StepResult r = env.step(action, obs);
    EXPECT_EQ(r.reward, env.x() > 5.0 ? 1.0f : 0.0f) << "step " << t << ", x " << env.x();
    passed = passed || env.x() > 5.0;
    if (r.truncated) break;
  }
  EXPECT_TRUE(passed) << "the gait ended at x = " << env.x();
}

TEST(BulletSparseHalfCheetah, StateAtTheThreshold) {
  BulletCheetah env = make_env(CheetahTask::sparse, 500);
  std::vector<float> obs(17), zero(6, 0.0f);
  env.reset(0, obs);
  auto qpos = env.qpos();
  const std::array<double, 9> qvel{};
  qpos[0] = 5.01;
  env.set_state(qpos, qvel);
  EXPECT_EQ(env.step(zero, obs).reward, 1.0f);
  qpos[0] = 4.99;
  env.set_state(qpos, qvel);
  EXPECT_EQ(env.step(zero, obs).reward, 0.0f);
}

TEST(BulletLocalMaxEscape, RewardBandsThroughTheEnv) {
  BulletCheetah env = make_env(CheetahTask::local_max_escape, 500);
  std::vector<float> obs(17), zero(6, 0.0f);
  env.reset(0, obs);
  auto qpos = env.qpos();
  const std::array<double, 9> qvel{};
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

TEST(BulletLocalMaxEscape, ScriptedGaitLeavesTheBandAndEscapes) {
  BulletCheetah env = make_env(CheetahTask::local_max_escape, 500);
  std::vector<float> obs(17), action(6);
  env.reset(1, obs);
  bool saw_minus_one = false, saw_hundred = false;
  for (int t = 0; t < 500; ++t) {
    gait(t, action);
    const StepResult r = env.step(action, obs);
    EXPECT_EQ(r.reward, static_cast<float>(mujoco::local_max_escape_reward(env.x())));
    saw_minus_one = saw_minus_one || r.reward == -1.0f;
    saw_hundred = saw_hundred || r.reward == 100.0f;
    if (r.truncated) break;
  }
  EXPECT_TRUE(saw_minus_one);
  EXPECT_TRUE(saw_hundred);
}

TEST(BulletCheetah, SameSeedSameRolloutAndProtocol) {
  BulletCheetah a = make_env(CheetahTask::run);
  std::vector<float> oa(17), ob(17), action(6);
  EXPECT_THROW(a.step(action, oa), EnvUsageError);
  for (int episode = 0; episode < 2; ++episode) {  // the second reset of `a` reuses nothing of the first
    BulletCheetah b = make_env(CheetahTask::run);
    a.reset(9, oa);
    b.reset(9, ob);
    EXPECT_EQ(oa, ob);
    for (int t = 0; t < 100; ++t) {
      gait(t, action);
      EXPECT_EQ(a.step(action, oa).reward, b.step(action, ob).reward);
    }
    EXPECT_EQ(oa, ob);
  }
  std::vector<float> wrong(5);
  EXPECT_THROW(a.step(wrong, oa), EnvUsageError);
  std::vector<float> nan(6, std::nanf(""));
  EXPECT_THROW(a.step(nan, oa), EnvUsageError);
}

TEST(BulletCheetah, ParametersAreTheMuJoCoTasks) {
  // every task takes the MuJoCo task's keys; model_dir only empty (there is no model file)
  for (CheetahTask task : {CheetahTask::run, CheetahTask::sparse, CheetahTask::local_max_escape}) {
    const ParamSchema schema = BulletCheetah::schema(task);
    const BulletCheetah::Config c = BulletCheetah::config_from(task, apply_schema(schema, Params{}));
    EXPECT_EQ(c.max_episode_steps, task == CheetahTask::run ? 1000 : 500);
    EXPECT_DOUBLE_EQ(c.reset_noise_scale, 0.1);
    Params given;
    given.set("model_dir", std::string("/some/folder"));
    EXPECT_THROW(BulletCheetah::config_from(task, apply_schema(schema, given)), ParamError);
  }
  Params sparse;
  sparse.set("goal_x", 3.0);
  sparse.set("symmetric", true);
  const auto c = BulletCheetah::config_from(CheetahTask::sparse, apply_schema(BulletCheetah::schema(CheetahTask::sparse), sparse));
  EXPECT_DOUBLE_EQ(c.goal_x, 3.0);
  EXPECT_TRUE(c.symmetric);
}

std::vector<std::uint32_t> run_recorded(BulletCheetah& env, Rng actions, int steps) {
  std::vector<float> obs(17), a(6);
  std::vector<std::uint32_t> bits;
  auto put = [&bits](float x) { bits.push_back(std::bit_cast<std::uint32_t>(x)); };
  for (int k = 0; k < steps; ++k) {
    for (float& x : a) x = actions.uniform(-1.0f, 1.0f);
    const StepResult r = env.step(a, obs);
    for (float x : obs) put(x);
    put(r.reward);
    bits.push_back(r.terminated * 2u + r.truncated);
    if (r.terminated || r.truncated) {
      env.reset(std::nullopt, obs);
      for (float x : obs) put(x);
    }
  }
  return bits;
}

TEST(BulletCheetah, SavedStateResumesBitForBit) {
  for (CheetahTask task : {CheetahTask::run, CheetahTask::sparse, CheetahTask::local_max_escape}) {
    SCOPED_TRACE(BulletCheetah::id(task));
    const int k = 25, m = 40;
    BulletCheetah original = make_env(task, 40);
    std::vector<float> obs(17), a(6);
    original.reset(5, obs);
    Rng before(17);
    for (int t = 0; t < k; ++t) {
      for (float& x : a) x = before.uniform(-1.0f, 1.0f);
      original.step(a, obs);
    }
    // then zero action until a foot is on the ground, so contact caches and warm starts are in play
    std::fill(a.begin(), a.end(), 0.0f);
    for (int t = 0; t < 10 && original.contact_points() == 0; ++t) original.step(a, obs);
    ASSERT_GT(original.contact_points(), 0);
    ArchiveWriter saved;
    ASSERT_TRUE(original.save_state(saved));
    const std::vector<std::uint8_t> bytes = saved.serialize();
    BulletCheetah restored = make_env(task, 40);
    restored.load_state(ArchiveReader::parse(bytes));
    EXPECT_EQ(restored.qpos(), original.qpos());
    EXPECT_EQ(restored.qvel(), original.qvel());
    EXPECT_EQ(restored.contact_points(), original.contact_points());
    const auto expected = run_recorded(original, Rng(18), m);
    const auto got = run_recorded(restored, Rng(18), m);
    ASSERT_EQ(got.size(), expected.size());
    const auto first = std::mismatch(got.begin(), got.end(), expected.begin());
    EXPECT_TRUE(first.first == got.end()) << "first difference at value " << (first.first - got.begin());
  }
}

TEST(BulletCheetah, LoadStateRejectsAnotherTasksState) {
  BulletCheetah run = make_env(CheetahTask::run);
  std::vector<float> obs(17);
  run.reset(1, obs);
  ArchiveWriter saved;
  run.save_state(saved);
  BulletCheetah sparse = make_env(CheetahTask::sparse);
  EXPECT_THROW(sparse.load_state(ArchiveReader::from(saved)), ArchiveError);
  const std::vector<float> zero(6, 0.0f);
  EXPECT_THROW(sparse.step(zero, obs), EnvUsageError);
}

#ifdef XPLORE_WITH_MUJOCO

std::string mujoco_model_dir() {
  return (std::filesystem::path(__FILE__).parent_path() / "../../plugins/envs/mujoco/models").lexically_normal();
}

mujoco::HalfCheetah make_mujoco(mujoco::CheetahTask task, int max_episode_steps = 1000) {
  mujoco::HalfCheetah::Config c;
  c.task = task;
  c.max_episode_steps = max_episode_steps;
  c.model_dir = mujoco_model_dir();
  return mujoco::HalfCheetah(c);
}

const char* kBodies[7] = {"torso", "bthigh", "bshin", "bfoot", "fthigh", "fshin", "ffoot"};

TEST(CrossEngine, MassesInertiasAndKinematicsMatchMuJoCo) {
  mujoco::HalfCheetah mj = make_mujoco(mujoco::CheetahTask::run);
  const mjModel* m = mj.model();
  const auto props = mass_properties();
  for (int b = 0; b < 7; ++b) {
    SCOPED_TRACE(kBodies[b]);
    const int id = mj_name2id(m, mjOBJ_BODY, kBodies[b]);
    EXPECT_NEAR(props[b].mass, m->body_mass[id], 1e-9);
    // principal moments: iyy, and the x-z block's eigenvalues
    const double tr = props[b].ixx + props[b].izz;
    const double det = props[b].ixx * props[b].izz - props[b].ixz * props[b].ixz;
    const double disc = std::sqrt(std::max(0.0, tr * tr / 4 - det));
    std::vector<double> ours{tr / 2 - disc, tr / 2 + disc, props[b].iyy};
    std::vector<double> theirs(m->body_inertia + 3 * id, m->body_inertia + 3 * id + 3);
    std::sort(ours.begin(), ours.end());
    std::sort(theirs.begin(), theirs.end());
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(ours[k], theirs[k], 1e-9 + 1e-9 * theirs[k]);
  }
  // the same joint state puts every centre of mass at the same place
  BulletCheetah bt = make_env(CheetahTask::run);
  std::vector<float> obs(17);
  mj.reset(0, obs);
  bt.reset(0, obs);
  for (const std::array<double, 9>& q : {std::array<double, 9>{}, std::array<double, 9>{0.3, -0.1, 0.4, 0.5, -0.6, 0.3, -0.8, 0.7, -0.4}}) {
    const std::array<double, 9> v{};
    mj.set_state(q, v);
    bt.set_state(q, v);
    for (int b = 0; b < 7; ++b) {
      const int id = mj_name2id(m, mjOBJ_BODY, kBodies[b]);
      const auto c = bt.body_com(b);
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(c[k], mj.data()->xipos[3 * id + k], 1e-9) << kBodies[b] << " axis " << k;
    }
  }
}

// Same seed (so the same start state: both draw Gym's noise from Rng(seed) in one order),
// same actions; the largest torso-height difference, both x at the end, the largest pitch.
struct Agreement {
  double max_height_diff = 0, mj_x = 0, bt_x = 0, mj_height = 0, bt_height = 0, mj_pitch = 0, bt_pitch = 0;
};

template <typename Policy>
Agreement compare(std::uint64_t seed, int steps, Policy policy) {
  mujoco::HalfCheetah mj = make_mujoco(mujoco::CheetahTask::run);
  BulletCheetah bt = make_env(CheetahTask::run);
  std::vector<float> om(17), ob(17), a(6);
  mj.reset(seed, om);
  bt.reset(seed, ob);
  EXPECT_EQ(om, ob) << "the start states differ";
  Agreement g;
  for (int t = 0; t < steps; ++t) {
    policy(t, a);
    mj.step(a, om);
    bt.step(a, ob);
    const double hm = mj.data()->qpos[1] + 0.7, hb = bt.torso_height();
    g.max_height_diff = std::max(g.max_height_diff, std::abs(hm - hb));
    g.mj_pitch = std::max(g.mj_pitch, std::abs(mj.data()->qpos[2]));
    g.bt_pitch = std::max(g.bt_pitch, std::abs(bt.qpos()[2]));
  }
  g.mj_x = mj.x();
  g.bt_x = bt.x();
  g.mj_height = mj.data()->qpos[1] + 0.7;
  g.bt_height = bt.torso_height();
  return g;
}

// Zero action for 200 steps from 5 seeds' starts. Measured: the torso heights differ by at
// most 0.027 m (Bullet settles 2.2-2.6 cm higher: MuJoCo's soft contacts, solref 0.02 and
// solimp 0 .. 0.8, let the capsules sink into the floor; Bullet's hard contacts do not),
// the final x by at most 0.013. Tolerances 0.05 m and 0.05: about twice and four times that.
TEST(CrossEngine, ZeroActionAgreesWithMuJoCo) {
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    const Agreement g = compare(seed, 200, [](int, std::vector<float>& a) { std::fill(a.begin(), a.end(), 0.0f); });
    std::printf("zero action, seed %llu, 200 steps: max |torso height diff| %.4f m; final height mujoco %.4f bullet %.4f; "
                "x mujoco %+.4f bullet %+.4f\n",
                static_cast<unsigned long long>(seed), g.max_height_diff, g.mj_height, g.bt_height, g.mj_x, g.bt_x);
    EXPECT_LT(g.max_height_diff, 0.05) << "seed " << seed;
    EXPECT_LT(std::abs(g.bt_x - g.mj_x), 0.05) << "seed " << seed;
  }
}

// The open-loop gait for 300 steps from 20 seeds' starts. It is chaotic: from some starts
// the cheetah stumbles onto its back or head (|pitch| above 1 rad at some step), and then
// it makes little progress; MuJoCo does so from 9 of the 20 starts, Bullet from 3 (one of
// them shared), measured. Progress is compared where both
// engines stay upright (9 starts measured): per start, Bullet's over MuJoCo's was 0.96 to
// 1.17 and the mean 1.08. Tolerances: each upright start within 30%, the mean within 15%,
// and at least 5 starts upright in both.
TEST(CrossEngine, ScriptedGaitProgressAgreesWithMuJoCo) {
  int upright = 0, mj_flips = 0, bt_flips = 0;
  double mj_sum = 0, bt_sum = 0;
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    const Agreement g = compare(seed, 300, gait);
    const bool mj_up = g.mj_pitch < 1.0, bt_up = g.bt_pitch < 1.0;
    mj_flips += !mj_up;
    bt_flips += !bt_up;
    std::printf("gait, seed %2llu, 300 steps: x mujoco %6.2f bullet %6.2f (ratio %5.2f); max |pitch| mujoco %.2f bullet %.2f%s\n",
                static_cast<unsigned long long>(seed), g.mj_x, g.bt_x, g.bt_x / g.mj_x, g.mj_pitch, g.bt_pitch,
                mj_up && bt_up ? "" : "  (stumbled)");
    if (mj_up && bt_up) {
      ++upright;
      mj_sum += g.mj_x;
      bt_sum += g.bt_x;
      EXPECT_NEAR(g.bt_x / g.mj_x, 1.0, 0.3) << "seed " << seed;
    }
  }
  std::printf("gait: upright in both %d of 20 (stumbled: mujoco %d, bullet %d); mean progress where upright: "
              "mujoco %.2f bullet %.2f, ratio %.3f\n",
              upright, mj_flips, bt_flips, mj_sum / upright, bt_sum / upright, bt_sum / mj_sum);
  ASSERT_GE(upright, 5);
  EXPECT_NEAR(bt_sum / mj_sum, 1.0, 0.15);
}

#endif  // XPLORE_WITH_MUJOCO

}  // namespace
}  // namespace xplore::bullet
