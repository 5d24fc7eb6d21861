// SPDX-License-Identifier: MIT
// Physics checks of the Fetch tasks: scripted policies succeed, random ones mostly fail,
// the goal layout and compute_reward agree with step, the gripper obeys the mocap, and a
// saved state resumes bit for bit.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "envs/mujoco/fetch.h"
#include "xplore/archive.h"
#include "xplore/rng.h"

namespace xplore::mujoco {
namespace {

// the models in the source tree (these tests link the plugin's sources, not its .so)
std::string source_model_dir() {
  return (std::filesystem::path(__FILE__).parent_path() / "../../plugins/envs/mujoco/models").lexically_normal();
}

Fetch make_env(FetchTask task) {
  Fetch::Config c;
  c.task = task;
  c.model_dir = source_model_dir();
  return Fetch(c);
}

// named views into the flat observation
struct View {
  std::span<const float> o;
  float grip(int i) const { return o[i]; }
  float object(int i) const { return o[3 + i]; }
  float finger(int i) const { return o[9 + i]; }
  float object_velocity(int i) const { return o[14 + i] + o[20 + i]; }  // relative + grip, times dt
  float grip_velocity(int i) const { return o[20 + i]; }                // times dt
  float goal(int i) const { return o[Fetch::kDesiredOffset + i]; }
};

// a Cartesian move of the grip point towards `target` (proportional, within one step's travel)
void move_towards(const View& v, const std::array<double, 3>& target, double gain, std::span<float> action) {
  for (int i = 0; i < 3; ++i) {
    action[i] = static_cast<float>(std::clamp(gain * (target[i] - v.grip(i)) / Fetch::kMaxMove, -1.0, 1.0));
  }
}

using Policy = std::function<void(const View&, int t, std::span<float>)>;
using PolicyFactory = std::function<Policy()>;

// Push: get behind the block on the line from the goal, then walk it along that line.
Policy make_pusher() {
  return [](const View& v, int, std::span<float> a) {
    a[3] = -1.0f;
    const double ox = v.object(0), oy = v.object(1), oz = v.object(2);
    double dx = v.goal(0) - ox, dy = v.goal(1) - oy;
    const double dist = std::hypot(dx, dy);
    if (dist < 0.015) return;  // there: hold still
    dx /= dist;
    dy /= dist;
    // the grip relative to the object: along the push line (negative behind) and across it
    const double rx = v.grip(0) - ox, ry = v.grip(1) - oy;
    const double along = rx * dx + ry * dy;
    const double side = -rx * dy + ry * dx;
    const double contact = 0.045;  // grip-to-centre distance when the shut fingers touch the object
    const bool low = v.grip(2) < oz + 0.015;
    if (low && along < -(contact - 0.015) && std::abs(side) < 0.015) {
      // push: a little past the contact point, steering the line back through the centre
      const double lead = std::min(0.5 * dist, 0.03);
      const double cx = ox - dx * (contact - lead) + dy * side * 0.5;
      const double cy = oy - dy * (contact - lead) - dx * side * 0.5;
      move_towards(v, {cx, cy, oz}, 1.0, a);
      return;
    }
    // otherwise get behind it: up clear of the object, across, then down
    const double px = ox - dx * (contact + 0.02), py = oy - dy * (contact + 0.02);
    const double to_start = std::hypot(v.grip(0) - px, v.grip(1) - py);
    const double clear = oz + 0.05;
    if (to_start > 0.01 && v.grip(2) < clear - 0.01 && std::hypot(rx, ry) < contact + 0.03) {
      move_towards(v, {v.grip(0), v.grip(1), clear + 0.01}, 1.0, a);  // straight up first
    } else if (to_start > 0.01) {
      move_towards(v, {px, py, to_start > 0.03 ? clear : v.grip(2)}, 1.0, a);
    } else {
      move_towards(v, {px, py, oz}, 1.0, a);  // down behind it
    }
  };
}

// the shut fingers seen from above: a box of half-size (0.02, 0.013) around the grip point
constexpr double kFingersHalfX = 0.02, kFingersHalfY = 0.013, kPuckRadius = 0.025;

// Slide: push the puck from behind, along the line from the puck to the goal, at the speed
// from which it would come to rest at the goal decelerating at 0.8 m/s^2, a little gentler
// than table friction's 0.98 m/s^2. The fingers bring the puck up to that speed, then ride
// just behind it, pushing it on when it falls short and dropping back when it runs fast,
// so far goals are reached in time and near ones are not overshot. A corner of the
// fingers pushes through the puck's centre along the line (a face would push along its
// own normal only), and the line turns across the puck's heading by as much as the
// heading strays from the goal. If the puck comes to rest away from the goal, the gripper
// goes round and pushes again. The policy keeps its own copy of the mocap target (home
// plus every move), so it says where the target goes, not where the lagging gripper is.
Policy make_slider() {
  struct State {
    std::array<double, 3> mocap{};  // the mocap target
    bool pushing = false;
    double speed = 0.0;           // the gripper's speed along the push
    double nx = 1.0, ny = 0.0;    // the push direction
    double n0x = 1.0, n0y = 0.0;  // the push direction when the push began
    bool corner = false;
    double cx = 0.0, cy = 0.0;  // the corner in use, from the grip point
    double ox = 0.0, oy = 0.0;  // the puck's centre from the grip point at contact
  };
  auto s = std::make_shared<State>();
  return [s](const View& v, int t, std::span<float> a) {
    const FetchFigures& f = Fetch::figures(FetchTask::slide);
    const double dt = 0.04, z0 = f.home[2], r = kPuckRadius;
    if (t == 0) {
      *s = State{};
      for (int i = 0; i < 3; ++i) s->mocap[i] = v.grip(i);
    }
    const double px = v.object(0), py = v.object(1);
    const double vx = v.object_velocity(0) / dt, vy = v.object_velocity(1) / dt;
    const double speed = std::hypot(vx, vy);
    const double gx = v.goal(0) - px, gy = v.goal(1) - py, dist = std::hypot(gx, gy);
    std::array<double, 3> want = s->mocap;  // hold still unless a phase below says otherwise

    // where the fingers touch for a push along n: a face when n is within 1 degree of its
    // normal, else the corner whose outward normals span n
    auto choose_contact = [&](double nx, double ny) {
      const double face = std::sin(std::numbers::pi / 180.0);
      s->nx = nx;
      s->ny = ny;
      s->corner = std::abs(nx) >= face && std::abs(ny) >= face;
      if (s->corner) {
        s->cx = nx > 0 ? kFingersHalfX : -kFingersHalfX;
        s->cy = ny > 0 ? kFingersHalfY : -kFingersHalfY;
        s->ox = s->cx + r * nx;
        s->oy = s->cy + r * ny;
      } else if (std::abs(ny) < face) {  // the front or back face, on one finger, clear of the slit
        s->ox = nx > 0 ? kFingersHalfX + r : -(kFingersHalfX + r);
        s->oy = 0.007;
      } else {  // a side face
        s->ox = 0.0;
        s->oy = ny > 0 ? kFingersHalfY + r : -(kFingersHalfY + r);
      }
    };

    if (!s->pushing && speed < 0.03 && dist > 0.035) {
      // get behind the puck, 4 mm short of touching it, at the start height; over the top
      // when the straight way passes within reach of it
      choose_contact(gx / dist, gy / dist);
      const double sx = px - s->ox - 0.004 * s->nx, sy = py - s->oy - 0.004 * s->ny;
      const double grip_x = v.grip(0), grip_y = v.grip(1);
      const double to_start = std::hypot(grip_x - sx, grip_y - sy);
      const double reach = r + 0.035;  // the puck's radius, the fingers' half-diagonal, a margin
      // the point of the straight way to the start nearest the puck
      const double ex = sx - grip_x, ey = sy - grip_y, len2 = ex * ex + ey * ey;
      const double u = len2 > 0 ? std::clamp(((px - grip_x) * ex + (py - grip_y) * ey) / len2, 0.0, 1.0) : 0.0;
      const bool way_clear = std::hypot(grip_x + u * ex - px, grip_y + u * ey - py) >= reach;
      const bool low = v.grip(2) < z0 + 0.035;
      const double over = z0 + 0.05;
      if (to_start < 0.003) {
        want = {sx, sy, z0};
        const double grip_speed = std::hypot(v.grip_velocity(0), v.grip_velocity(1)) / dt;
        if (grip_speed < 0.05 && std::abs(v.grip(2) - z0) < 0.003) {
          s->pushing = true;
          s->speed = 0.0;
          s->n0x = s->nx;
          s->n0y = s->ny;
        }
      } else if (way_clear || to_start < 0.01) {
        want = {sx, sy, z0};
      } else if (low && std::hypot(grip_x - px, grip_y - py) < reach + 0.07) {
        want = {grip_x, grip_y, over};  // straight up first
      } else {
        want = {sx, sy, over};
      }
    }

    if (s->pushing) {
      // the speed to come to rest at the goal, reached gradually (half the gap per step)
      // so that the fingers do not kick the puck past it
      const double along = dist > 0.03 ? dist : gx * s->nx + gy * s->ny;
      const double needed = std::sqrt(2.0 * 0.8 * std::max(along - speed * dt, 0.0));
      s->speed = std::min({s->speed + std::clamp(0.5 * (needed - s->speed), 0.03, 0.3), needed, 1.25});
      // steer while far enough for the direction to the goal to be steady
      double nx = s->nx, ny = s->ny;
      if (dist > 0.03) {
        nx = gx / dist;
        ny = gy / dist;
        if (speed > 0.1) {
          nx += 0.5 * (gx / dist - vx / speed);
          ny += 0.5 * (gy / dist - vy / speed);
        }
        const double n = std::hypot(nx, ny);
        nx /= n;
        ny /= n;
      }
      s->nx = nx;
      s->ny = ny;
      if (s->corner) {
        s->ox = s->cx + r * nx;
        s->oy = s->cy + r * ny;
      }
      // along n at the push speed; across n, towards where the contact lines up with the
      // puck's centre at the next step, at most 5 mm a step
      const double mx = s->mocap[0] + s->speed * dt * nx, my = s->mocap[1] + s->speed * dt * ny;
      const double lx = px + vx * dt - s->ox, ly = py + vy * dt - s->oy;
      const double across = std::clamp(-(lx - mx) * ny + (ly - my) * nx, -0.005, 0.005);
      want = {mx - ny * across, my + nx * across, z0};
      // done when the puck is there or has crossed the goal's line across the push
      if (dist < 0.01 || gx * s->n0x + gy * s->n0y < 0.003) {
        s->pushing = false;
        want = s->mocap;
      }
    }

    // the action moves the mocap target by a * 0.05, clamped to the workspace, as the env does
    for (int i = 0; i < 3; ++i) {
      a[i] = static_cast<float>(std::clamp((want[i] - s->mocap[i]) / Fetch::kMaxMove, -1.0, 1.0));
      s->mocap[i] = std::clamp(s->mocap[i] + static_cast<double>(a[i]) * Fetch::kMaxMove, f.workspace_low[i],
                               f.workspace_high[i]);
    }
    a[3] = -1.0f;
  };
}

// PickAndPlace: open above the block, descend, shut the fingers, carry it to the goal.
Policy make_picker() {
  auto phase = std::make_shared<int>(0);
  auto hold = std::make_shared<int>(0);
  return [phase, hold](const View& v, int t, std::span<float> a) {
    if (t == 0) *phase = 0;
    const std::array<double, 3> obj{v.object(0), v.object(1), v.object(2)};
    const double xy = std::hypot(v.grip(0) - obj[0], v.grip(1) - obj[1]);
    const double dz = v.grip(2) - obj[2];
    switch (*phase) {
      case 0:  // above the block, fingers open
        a[3] = 1.0f;
        move_towards(v, {obj[0], obj[1], obj[2] + 0.06}, 1.0, a);
        if (xy < 0.008) *phase = 1;
        break;
      case 1:  // down around it
        a[3] = 1.0f;
        move_towards(v, obj, 1.0, a);
        if (xy > 0.02) *phase = 0;
        if (std::abs(dz) < 0.008) {
          *phase = 2;
          *hold = 0;
        }
        break;
      case 2:  // shut the fingers
        a[0] = a[1] = a[2] = 0.0f;
        a[3] = -1.0f;
        if (++*hold >= 3) *phase = 3;
        break;
      default:  // carry; start over if the block was lost
        a[3] = -1.0f;
        move_towards(v, {v.goal(0), v.goal(1), v.goal(2)}, 1.0, a);
        for (int i = 0; i < 3; ++i) a[i] = std::clamp(a[i], -0.5f, 0.5f);  // gently, so it does not slip
        if (xy > 0.03 || std::abs(dz) > 0.03) *phase = 0;
        break;
    }
  };
}

// uniform random actions from a seeded stream
Policy make_random(std::uint64_t seed) {
  auto rng = std::make_shared<Rng>(seed);
  return [rng](const View&, int, std::span<float> a) {
    for (float& x : a) x = rng->uniform(-1.0f, 1.0f);
  };
}

// runs seeded episodes; returns the fraction whose last step was a success
double success_rate(FetchTask task, const std::function<Policy(int episode)>& policy_for, int episodes) {
  Fetch env = make_env(task);
  std::vector<float> obs(Fetch::kFlatDim), action(Fetch::kActionDim);
  int successes = 0;
  for (int e = 0; e < episodes; ++e) {
    env.reset(1000 + e, obs);
    Policy policy = policy_for(e);
    StepResult r;
    for (int t = 0; t < env.spec().max_episode_steps; ++t) {
      std::fill(action.begin(), action.end(), 0.0f);
      policy(View{obs}, t, action);
      r = env.step(action, obs);
      // the reward is the sparse one and agrees with compute_reward on the new goals
      const auto o = std::span<const float>(obs);
      EXPECT_EQ(r.reward, env.compute_reward(o.subspan(25, 3), o.subspan(28, 3)));
      EXPECT_EQ(r.reward, r.is_success == 1.0f ? 0.0f : -1.0f);
      if (r.truncated) break;
    }
    successes += r.is_success == 1.0f ? 1 : 0;
  }
  return static_cast<double>(successes) / episodes;
}

const char* name(FetchTask task) { return Fetch::figures(task).id; }

void check_scripted(FetchTask task, const std::function<Policy(int)>& scripted, double required) {
  const double scripted_rate = success_rate(task, scripted, 50);
  const double random_rate = success_rate(task, [](int e) { return make_random(77 + e); }, 50);
  std::printf("%s: scripted success %.2f, random success %.2f (50 seeded episodes each)\n", name(task), scripted_rate,
              random_rate);
  EXPECT_GE(scripted_rate, required);
  EXPECT_LT(random_rate, scripted_rate);
}

TEST(FetchPush, ScriptedPusherSucceeds) {
  check_scripted(FetchTask::push, [](int) { return make_pusher(); }, 0.9);
}

// The episode measures of a scripted pusher (it reaches the block, moves it, and leaves it
// at the goal where it succeeds) against an arm that stays still (the block never moves,
// the grip never comes nearer than where the block started, at least 0.1 m away in xy)
TEST(FetchPush, EpisodeMeasuresTellAPusherFromAStillArm) {
  Fetch env = make_env(FetchTask::push);
  ASSERT_EQ(env.spec().episode_measures,
            (std::vector<std::string>{"object_moved", "grip_object_min", "goal_distance", "object_dropped"}));
  std::vector<float> obs(Fetch::kFlatDim), action(Fetch::kActionDim);
  std::array<double, 4> m{};
  for (int e = 0; e < 20; ++e) {
    for (bool pushing : {true, false}) {
      env.reset(1000 + e, obs);
      const double start_goal = std::hypot(obs[28] - obs[3], obs[29] - obs[4], obs[30] - obs[5]);
      Policy policy = make_pusher();
      StepResult r;
      for (int t = 0; t < env.spec().max_episode_steps; ++t) {
        std::fill(action.begin(), action.end(), 0.0f);
        if (pushing) policy(View{obs}, t, action);
        r = env.step(action, obs);
      }
      env.measure_episode(m);
      const double end_goal = std::hypot(obs[28] - obs[3], obs[29] - obs[4], obs[30] - obs[5]);
      EXPECT_NEAR(m[2], end_goal, 1e-6) << "goal_distance, episode " << e;
      EXPECT_EQ(m[3], 0.0) << "object_dropped, episode " << e;
      if (pushing) {
        EXPECT_LT(m[1], 0.05) << "grip_object_min of the pusher, episode " << e;
        if (r.is_success == 1.0f) EXPECT_LT(m[2], 0.05);
        if (start_goal > 0.1) EXPECT_GT(m[0], 0.05) << "object_moved of the pusher, episode " << e;
      } else {
        EXPECT_LT(m[0], 1e-3) << "object_moved of a still arm, episode " << e;
        EXPECT_GT(m[1], 0.09) << "grip_object_min of a still arm, episode " << e;
        EXPECT_NEAR(m[2], start_goal, 1e-3) << "goal_distance of a still arm, episode " << e;
      }
    }
  }
}

TEST(FetchSlide, ScriptedSliderSucceeds) {
  check_scripted(FetchTask::slide, [](int) { return make_slider(); }, 0.9);
}

TEST(FetchPickAndPlace, ScriptedPickerSucceeds) {
  check_scripted(FetchTask::pick_and_place, [](int) { return make_picker(); }, 0.9);
}

TEST(Fetch, SpecGoalLayoutAndSampling) {
  for (FetchTask task : {FetchTask::push, FetchTask::slide, FetchTask::pick_and_place}) {
    Fetch env = make_env(task);
    const EnvSpec& spec = env.spec();
    ASSERT_TRUE(spec.goal.has_value());
    EXPECT_EQ(spec.observation.dim(), 31u);
    EXPECT_EQ(spec.goal->goal_dim, 3u);
    EXPECT_EQ(spec.goal->achieved_offset, 25u);
    EXPECT_EQ(spec.goal->desired_offset, 28u);
    EXPECT_EQ(spec.action.dim(), 4u);
    EXPECT_EQ(spec.max_episode_steps, 50);
    EXPECT_NEAR(env.dt(), 0.04, 1e-12);
    const FetchFigures& f = Fetch::figures(task);
    std::vector<float> obs(31);
    int lifted = 0;
    for (std::uint64_t seed = 0; seed < 200; ++seed) {
      env.reset(seed, obs);
      // the grip starts at home; the object at least 0.1 away in xy, within obj_range
      for (int i = 0; i < 3; ++i) EXPECT_NEAR(obs[i], f.home[i], 2e-3);
      const double ox = obs[3] - f.home[0], oy = obs[4] - f.home[1];
      EXPECT_GE(std::hypot(ox, oy), 0.1 - 1e-6);
      EXPECT_LE(std::max(std::abs(ox), std::abs(oy)), f.obj_range + 1e-6);
      // the achieved goal is the object; the goal lies within target_range of home + offset
      for (int i = 0; i < 3; ++i) EXPECT_EQ(obs[25 + i], obs[3 + i]);
      for (int i = 0; i < 2; ++i) {
        EXPECT_LE(std::abs(obs[28 + i] - f.home[i] - f.target_offset[i]), f.target_range + 1e-6);
      }
      EXPECT_GE(obs[30], f.object_height - 1e-6);
      lifted += obs[30] > f.object_height + 1e-4 ? 1 : 0;
    }
    if (f.target_in_the_air) {
      EXPECT_GT(lifted, 70);  // about half of 200
      EXPECT_LT(lifted, 130);
    } else {
      EXPECT_EQ(lifted, 0);
    }
  }
}

TEST(Fetch, ComputeRewardForSubstitutedGoals) {
  Fetch env = make_env(FetchTask::push);
  const float a[3] = {1.0f, 0.7f, 0.42f};
  const float near[3] = {1.0f, 0.7f + 0.049f, 0.42f};
  const float far[3] = {1.0f, 0.7f + 0.051f, 0.42f};
  EXPECT_EQ(env.compute_reward(a, a), 0.0f);
  EXPECT_EQ(env.compute_reward(a, near), 0.0f);
  EXPECT_EQ(env.compute_reward(a, far), -1.0f);
  const float short_goal[2] = {1.0f, 0.7f};
  EXPECT_THROW(env.compute_reward(a, short_goal), EnvUsageError);

  Fetch::Config dense;
  dense.task = FetchTask::push;
  dense.dense = true;
  dense.model_dir = source_model_dir();
  Fetch dense_env(dense);
  EXPECT_NEAR(dense_env.compute_reward(a, far), -0.051f, 1e-6);
}

TEST(Fetch, GripperFollowsTheMocapAndFingersObeyTheTask) {
  for (FetchTask task : {FetchTask::push, FetchTask::pick_and_place}) {
    Fetch env = make_env(task);
    std::vector<float> obs(31);
    env.reset(3, obs);
    const float start[3] = {obs[0], obs[1], obs[2]};
    // 4 steps of +x then a rest: the grip moves 4 * 0.05 = 0.2 and settles there
    const float right[4] = {1.0f, 0.0f, 0.0f, 1.0f};
    const float rest[4] = {0.0f, 0.0f, 0.0f, 1.0f};
    for (int t = 0; t < 4; ++t) env.step(right, obs);
    for (int t = 0; t < 3; ++t) env.step(rest, obs);
    EXPECT_NEAR(obs[0] - start[0], 0.2, 2e-3);
    EXPECT_NEAR(obs[1], start[1], 1e-3);
    EXPECT_NEAR(obs[2], start[2], 2e-3);
    // a[3] = 1 opens the fingers where they are free, and does nothing where they are held shut
    const bool free_fingers = task == FetchTask::pick_and_place;
    EXPECT_NEAR(obs[9], free_fingers ? 0.05 : 0.0, 2e-3);
    EXPECT_NEAR(obs[10], free_fingers ? 0.05 : 0.0, 2e-3);
  }
}

// the scripted policy of a task
Policy scripted(FetchTask task) {
  switch (task) {
    case FetchTask::push: return make_pusher();
    case FetchTask::slide: return make_slider();
    case FetchTask::pick_and_place: return make_picker();
  }
  return make_pusher();
}

// whether any finger or the palm touches the object now
bool gripper_touches_object(const Fetch& env) {
  const mjModel* m = env.model();
  const mjData* d = env.data();
  const int object = mj_name2id(m, mjOBJ_BODY, "object");
  for (int i = 0; i < d->ncon; ++i) {
    const int b1 = m->geom_bodyid[d->contact[i].geom1], b2 = m->geom_bodyid[d->contact[i].geom2];
    const int other = b1 == object ? b2 : b2 == object ? b1 : -1;
    if (other < 0) continue;
    const std::string body = mj_id2name(m, mjOBJ_BODY, other);
    if (body == "gripper" || body == "finger_l" || body == "finger_r") return true;
  }
  return false;
}

// Takes `steps` steps from where the env is (`obs` its last observation, `t` its step in
// the episode), with actions from `act`, resetting without a seed whenever an episode
// ends; returns every observation and step result as raw bits.
std::vector<std::uint32_t> run_recorded(Fetch& env, std::vector<float> obs, int t, int steps,
                                        const std::function<void(const View&, int, std::span<float>)>& act) {
  std::vector<std::uint32_t> bits;
  auto put = [&bits](float x) { bits.push_back(std::bit_cast<std::uint32_t>(x)); };
  for (int k = 0; k < steps; ++k) {
    std::array<float, 4> a{};
    act(View{obs}, t++, a);
    const StepResult r = env.step(a, obs);
    for (float x : obs) put(x);
    put(r.reward);
    put(r.is_success);
    bits.push_back(r.terminated * 2u + r.truncated);
    if (r.terminated || r.truncated) {
      env.reset(std::nullopt, obs);
      for (float x : obs) put(x);
      t = 0;
    }
  }
  return bits;
}

TEST(Fetch, SavedStateResumesBitForBit) {
  for (FetchTask task : {FetchTask::push, FetchTask::slide, FetchTask::pick_and_place}) {
    SCOPED_TRACE(name(task));
    // k steps of the scripted policy: until the gripper is on the object, so that the
    // saved warm start holds contact forces
    const int m = 60;
    Fetch original = make_env(task);
    std::vector<float> obs(Fetch::kFlatDim);
    original.reset(21, obs);
    Policy policy = scripted(task);
    int k = 0;
    while (k < 30 && !(k >= 8 && gripper_touches_object(original))) {
      std::array<float, 4> a{};
      policy(View{obs}, k++, a);
      original.step(a, obs);
    }
    ASSERT_LT(k, 30) << "the gripper never reached the object";
    ArchiveWriter saved;
    ASSERT_TRUE(original.save_state(saved));
    const std::vector<std::uint8_t> bytes = saved.serialize();

    // m more steps of the policy, on past the episode's end into one begun without a seed
    std::vector<std::array<float, 4>> actions;
    const auto expected = run_recorded(original, obs, k, m, [&](const View& v, int t, std::span<float> a) {
      policy(v, t, a);
      actions.emplace_back();
      std::copy(a.begin(), a.end(), actions.back().begin());
    });

    // a fresh env, never reset, given the saved state, takes the same actions
    Fetch restored = make_env(task);
    restored.load_state(ArchiveReader::parse(bytes));
    // what it holds now is the state as saved, to the bit
    ArchiveWriter again;
    ASSERT_TRUE(restored.save_state(again));
    EXPECT_TRUE(again.serialize() == bytes) << "load_state then save_state changed the state";
    std::size_t next = 0;
    const auto got = run_recorded(restored, obs, k, m, [&](const View&, int, std::span<float> a) {
      std::copy(actions[next].begin(), actions[next].end(), a.begin());
      ++next;
    });
    ASSERT_EQ(got.size(), expected.size());
    const auto first = std::mismatch(got.begin(), got.end(), expected.begin());
    EXPECT_TRUE(first.first == got.end()) << "first difference at value " << (first.first - got.begin());
  }
}

// MuJoCo 2.2's mj_forward normalises free-joint quaternions in qpos in place, and a
// normalised quaternion is not always a fixed point of that in floating point: whether the
// saved one is depends on the trajectory, so this sets one that is not (taken from a real
// PickAndPlace run) and checks that load_state keeps its bits, as the saved run's next
// step starts from them.
TEST(Fetch, LoadStateKeepsTheSavedQuaternionBits) {
  Fetch original = make_env(FetchTask::push);
  std::vector<float> obs(Fetch::kFlatDim);
  original.reset(3, obs);
  const float zero[4] = {0.0f, 0.0f, 0.0f, 0.0f};
  for (int k = 0; k < 3; ++k) original.step(zero, obs);
  ArchiveWriter saved;
  ASSERT_TRUE(original.save_state(saved));
  std::vector<double> qpos = ArchiveReader::from(saved).get_double_vector("mj_qpos");
  const mjModel* m = original.model();
  double* quat = qpos.data() + m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, "object")] + 3;
  const double q[4] = {0x1.ffffffd875c8fp-1, 0x1.70e9f707f8ff8p-16, -0x1.adef79243cc96p-22, 0x1.87b8f684ef082p-14};
  std::copy(q, q + 4, quat);
  double normalised[4] = {q[0], q[1], q[2], q[3]};
  mju_normalize4(normalised);
  ASSERT_FALSE(std::equal(q, q + 4, normalised)) << "the quaternion is a fixed point of mju_normalize4";
  saved.put_doubles("mj_qpos", qpos);
  const std::vector<std::uint8_t> bytes = saved.serialize();

  Fetch restored = make_env(FetchTask::push);
  restored.load_state(ArchiveReader::parse(bytes));
  EXPECT_TRUE(std::equal(qpos.begin(), qpos.end(), restored.data()->qpos));
  ArchiveWriter again;
  ASSERT_TRUE(restored.save_state(again));
  EXPECT_TRUE(again.serialize() == bytes) << "load_state then save_state changed the state";
}

TEST(Fetch, LoadStateRejectsAnotherEnvsStateAndChangesNothing) {
  Fetch push = make_env(FetchTask::push);
  std::vector<float> obs(Fetch::kFlatDim);
  push.reset(1, obs);
  ArchiveWriter saved;
  push.save_state(saved);

  // another task's state
  Fetch slide = make_env(FetchTask::slide);
  EXPECT_THROW(slide.load_state(ArchiveReader::from(saved)), ArchiveError);
  // a state whose physics does not fit the model: refused, and the env is left as it was
  saved.put_doubles("mj_qpos", std::vector<double>(3, 0.0));
  Fetch fresh = make_env(FetchTask::push);
  EXPECT_THROW(fresh.load_state(ArchiveReader::from(saved)), ArchiveError);
  const float zero[4] = {0.0f, 0.0f, 0.0f, 0.0f};
  EXPECT_THROW(fresh.step(zero, obs), EnvUsageError);  // still before its first reset
}

}  // namespace
}  // namespace xplore::mujoco
