// SPDX-License-Identifier: MIT
// The Fetch tasks: Gym's v1 action scaling, observation, goal sampling and sparse reward
// on our gripper of primitives (models/fetch_*.xml).
#include "fetch.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "model_files.h"
#include "rotations.h"

namespace xplore::mujoco {
namespace {

// the Push and PickAndPlace table: half-size (0.25, 0.35, 0.2) at (1.3, 0.75, 0.2)
constexpr double kTableTop = 0.4;
// the lowest grip point: fingertips (0.02 below it) stay 2 mm above the table
constexpr double kGripFloor = kTableTop + 0.022;
constexpr double kGripCeiling = kTableTop + 0.6;

// Gym's v1 Fetch start: the grip point at (1.342, 0.749), at the block's centre height,
// plus the task's extra height; Slide's robot stands 0.355 further back (slide0 0.05, not 0.405)
const FetchFigures kPush{"mujoco/FetchPush-v1", "fetch_push.xml", true, {1.342, 0.749, 0.425}, 0.425,
                         0.15, 0.15, {0.0, 0.0, 0.0}, false,
                         {1.05, 0.40, kGripFloor}, {1.55, 1.10, kGripCeiling}};
const FetchFigures kSlide{"mujoco/FetchSlide-v1", "fetch_slide.xml", true, {0.987, 0.749, 0.425}, 0.42,
                          0.1, 0.3, {0.4, 0.0, 0.0}, false,
                          {0.6994, 0.3002, kGripFloor}, {1.9494, 1.2002, kGripCeiling}};
const FetchFigures kPickAndPlace{"mujoco/FetchPickAndPlace-v1", "fetch_pick_and_place.xml", false,
                                 {1.342, 0.749, 0.625}, 0.425, 0.15, 0.15, {0.0, 0.0, 0.0}, true,
                                 {1.05, 0.40, kGripFloor}, {1.55, 1.10, kGripCeiling}};

double distance(std::span<const float> a, std::span<const float> b) {
  double s = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double e = static_cast<double>(a[i]) - static_cast<double>(b[i]);
    s += e * e;
  }
  return std::sqrt(s);
}

}  // namespace

const FetchFigures& Fetch::figures(FetchTask task) {
  switch (task) {
    case FetchTask::push: return kPush;
    case FetchTask::slide: return kSlide;
    case FetchTask::pick_and_place: return kPickAndPlace;
  }
  return kPush;
}

const ConfigSchema<Fetch::Config>& Fetch::config_schema(FetchTask task) {
  static const auto make = [](FetchTask t) {
    Config defaults;
    defaults.task = t;
    ConfigSchema<Config> s(defaults);
    s.add("max_episode_steps", &Config::max_episode_steps, "steps after which the episode is truncated (Gym's 50)")
        .at_least(1);
    s.add_choice("reward_type", &Config::dense, {{"sparse", false}, {"dense", true}},
                 "\"sparse\": -(d > distance_threshold); \"dense\": -d");
    s.add("distance_threshold", &Config::distance_threshold, "success radius in metres around the goal")
        .range(1e-6, 10.0);
    s.add("model_dir", &Config::model_dir,
          std::string("folder holding ") + figures(t).model_file +
              " and its includes (empty: mujoco_models beside the plugin)");
    return s;
  };
  static const ConfigSchema<Config> schemas[] = {make(FetchTask::push), make(FetchTask::slide),
                                                 make(FetchTask::pick_and_place)};
  return schemas[static_cast<int>(task)];
}

Fetch::Fetch(Config config)
    : config_(std::move(config)),
      figures_(figures(config_.task)),
      sim_(find_model(figures_.model_file, config_.model_dir)),
      episode_(figures_.id) {
  dt_ = sim_.model()->opt.timestep * kSubsteps;
  grip_site_ = sim_.id(mjOBJ_SITE, "grip");
  object_site_ = sim_.id(mjOBJ_SITE, "object");
  mocap_ = sim_.model()->body_mocapid[sim_.id(mjOBJ_BODY, "mocap")];
  if (mocap_ < 0) throw std::runtime_error(std::string(figures_.model_file) + ": body 'mocap' is not a mocap body");
  grip_qpos_ = sim_.qpos_address("grip_x");
  if (sim_.qpos_address("grip_y") != grip_qpos_ + 1 || sim_.qpos_address("grip_z") != grip_qpos_ + 2) {
    throw std::runtime_error(std::string(figures_.model_file) + ": grip_x, grip_y, grip_z must be consecutive");
  }
  object_qpos_ = sim_.qpos_address("object");
  const char* fingers[2] = {"finger_l", "finger_r"};
  for (int i = 0; i < 2; ++i) {
    finger_qpos_[i] = sim_.qpos_address(fingers[i]);
    finger_dof_[i] = sim_.dof_address(fingers[i]);
    finger_actuator_[i] = sim_.id(mjOBJ_ACTUATOR, fingers[i]);
    // Push and Slide hold the fingers shut: a servo could be wedged open by a press on
    // the object, so the joint range itself shrinks to the closed position
    if (figures_.block_gripper) {
      const int j = sim_.id(mjOBJ_JOINT, fingers[i]);
      sim_.model()->jnt_range[2 * j] = sim_.model()->jnt_range[2 * j + 1] = 0.0;
    }
  }

  // Gym's Box(-inf, inf) parts; Xplore's boxes are bounded, so the float range
  const float big = std::numeric_limits<float>::max();
  spec_.observation = Space::box(kFlatDim, -big, big);
  spec_.action = Space::box(kActionDim, -1.0f, 1.0f);
  spec_.max_episode_steps = config_.max_episode_steps;
  spec_.goal = GoalLayout{kGoalDim, kAchievedOffset, kDesiredOffset};
  spec_.episode_measures = {"object_moved", "grip_object_min", "goal_distance", "object_dropped"};
}

void Fetch::reset(std::optional<std::uint64_t> seed, std::span<float> observation) {
  episode_.check_size("observation buffer", observation.size(), kFlatDim);
  if (seed) rng_ = Rng(*seed);
  const mjModel* m = sim_.model();
  mjData* d = sim_.data();
  sim_.reset();
  const Vec3& home = figures_.home;

  // the gripper and its mocap target at the start position, fingers shut
  for (int i = 0; i < 3; ++i) {
    d->qpos[grip_qpos_ + i] = home[i];
    d->mocap_pos[3 * mocap_ + i] = home[i];
  }
  d->mocap_quat[4 * mocap_] = 1.0;
  for (int i = 1; i < 4; ++i) d->mocap_quat[4 * mocap_ + i] = 0.0;
  for (int i = 0; i < 2; ++i) {
    d->qpos[finger_qpos_[i]] = 0.0;
    d->ctrl[finger_actuator_[i]] = 0.0;
  }

  // the object: gripper xy + U(+-obj_range), drawn again while within 0.1 of the gripper
  double ox = 0.0, oy = 0.0;
  const auto r = static_cast<float>(figures_.obj_range);
  do {
    ox = home[0] + rng_.uniform(-r, r);
    oy = home[1] + rng_.uniform(-r, r);
  } while (std::hypot(ox - home[0], oy - home[1]) < 0.1);
  double* q = d->qpos + object_qpos_;
  q[0] = ox;
  q[1] = oy;
  q[2] = figures_.object_height;
  q[3] = 1.0;
  q[4] = q[5] = q[6] = 0.0;

  // the goal: start + U(+-target_range) per axis + offset, on the table, or lifted half the time
  const auto t = static_cast<float>(figures_.target_range);
  for (int i = 0; i < 3; ++i) goal_[i] = home[i] + rng_.uniform(-t, t) + figures_.target_offset[i];
  goal_[2] = figures_.object_height;
  if (figures_.target_in_the_air && rng_.uniform() < 0.5f) goal_[2] += rng_.uniform(0.0f, 0.45f);

  mj_forward(m, d);
  const double* object = d->site_xpos + 3 * object_site_;
  std::copy(object, object + 3, object_start_.begin());
  measures_ = {0.0, std::numeric_limits<double>::infinity(), 0.0, 0.0};
  update_measures();
  episode_.begin();
  write_observation(observation);
}

StepResult Fetch::step(std::span<const float> action, std::span<float> observation) {
  episode_.check_step(action, kActionDim, observation, kFlatDim);
  episode_.check_finite(action);
  const mjModel* m = sim_.model();
  mjData* d = sim_.data();

  // Gym's scaling: the mocap target moves by a[0:3] * 0.05 (clamped to the workspace here)
  double* target = d->mocap_pos + 3 * mocap_;
  for (int i = 0; i < 3; ++i) {
    const double a = std::clamp(static_cast<double>(action[i]), -1.0, 1.0);
    target[i] = std::clamp(target[i] + a * kMaxMove, figures_.workspace_low[i], figures_.workspace_high[i]);
  }
  // a[3] moves both finger targets from where the fingers are (Gym's ctrl = qpos + a[3])
  const double grip = std::clamp(static_cast<double>(action[3]), -1.0, 1.0);
  for (int i = 0; i < 2; ++i) {
    const int u = finger_actuator_[i];
    const double wanted = figures_.block_gripper ? 0.0 : d->qpos[finger_qpos_[i]] + grip;
    d->ctrl[u] = std::clamp(wanted, m->actuator_ctrlrange[2 * u], m->actuator_ctrlrange[2 * u + 1]);
  }

  for (int k = 0; k < kSubsteps; ++k) mj_step(m, d);
  // mj_step leaves positions and velocities of bodies from before its last integration:
  // bring the kinematics up to the new state before reading sites
  mj_kinematics(m, d);
  mj_comPos(m, d);
  mj_comVel(m, d);
  update_measures();

  write_observation(observation);
  const auto obs = std::span<const float>(observation);
  StepResult r;
  const auto achieved = obs.subspan(kAchievedOffset, kGoalDim);
  const auto desired = obs.subspan(kDesiredOffset, kGoalDim);
  r.reward = compute_reward(achieved, desired);
  r.is_success = distance(achieved, desired) < config_.distance_threshold ? 1.0f : 0.0f;
  r.truncated = episode_.count_step(config_.max_episode_steps);
  episode_.end_if(r.truncated);
  return r;
}

bool Fetch::save_state(ArchiveWriter& out) const {
  episode_.save(out);
  out.put_rng("rng", rng_);
  out.put_doubles("goal", goal_);
  out.put_doubles("object_start", object_start_);
  out.put_doubles("measures", measures_);
  sim_.save(out);
  return true;
}

void Fetch::load_state(const ArchiveReader& in) {
  // read everything before changing anything, so a bad archive leaves the env as it was
  EpisodeGuard episode = episode_;
  episode.load(in);
  Rng rng;
  in.get_rng("rng", rng);
  Vec3 goal;
  in.get_doubles("goal", goal);
  // states saved before the env measured its episodes: the measures start from here
  const bool measured = in.has("measures");
  Vec3 object_start{};
  std::array<double, 4> measures{};
  if (measured) {
    in.get_doubles("object_start", object_start);
    in.get_doubles("measures", measures);
  }
  sim_.load(in);
  episode_ = std::move(episode);
  rng_ = rng;
  goal_ = goal;
  if (measured) {
    object_start_ = object_start;
    measures_ = measures;
  } else {
    const double* object = sim_.data()->site_xpos + 3 * object_site_;
    std::copy(object, object + 3, object_start_.begin());
    measures_ = {0.0, std::numeric_limits<double>::infinity(), 0.0, 0.0};
    update_measures();
  }
}

void Fetch::update_measures() {
  const mjData* d = sim_.data();
  const double* grip = d->site_xpos + 3 * grip_site_;
  const double* object = d->site_xpos + 3 * object_site_;
  auto dist = [](const double* a, const double* b) { return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]); };
  measures_[0] = std::max(measures_[0], dist(object, object_start_.data()));
  measures_[1] = std::min(measures_[1], dist(grip, object));
  measures_[2] = dist(object, goal_.data());
  measures_[3] = object[2] < kTableTop ? 1.0 : 0.0;
}

void Fetch::measure_episode(std::span<double> out) const {
  episode_.check_size("measure buffer", out.size(), measures_.size());
  std::copy(measures_.begin(), measures_.end(), out.begin());
}

bool Fetch::render(int width, int height, Frame& frame) {
  if (!renderer_) {
    CameraView view;
    view.lookat[0] = 1.25;
    view.lookat[1] = 0.75;
    view.lookat[2] = 0.45;
    view.distance = 1.3;
    view.azimuth = 150;
    view.elevation = -25;
    renderer_ = std::make_unique<SceneRenderer>(sim_.model(), view);
  }
  Marker goal;  // green: the object itself is red
  std::copy(goal_.begin(), goal_.end(), goal.pos);
  goal.rgba[0] = 0.1f;
  goal.rgba[1] = 0.9f;
  goal.rgba[2] = 0.2f;
  renderer_->render(sim_.data(), width, height, std::span<const Marker>(&goal, 1), frame);
  return true;
}

float Fetch::compute_reward(std::span<const float> achieved, std::span<const float> desired) const {
  episode_.check_size("achieved goal", achieved.size(), kGoalDim);
  episode_.check_size("desired goal", desired.size(), kGoalDim);
  const double d = distance(achieved, desired);
  if (config_.dense) return static_cast<float>(-d);
  return d > config_.distance_threshold ? -1.0f : 0.0f;
}

void Fetch::write_observation(std::span<float> observation) const {
  const mjModel* m = sim_.model();
  mjData* d = sim_.data();
  const double* grip = d->site_xpos + 3 * grip_site_;
  const double* object = d->site_xpos + 3 * object_site_;
  // site velocities in the world frame: [angular 3, linear 3]
  mjtNum grip_vel[6], object_vel[6];
  mj_objectVelocity(m, d, mjOBJ_SITE, grip_site_, grip_vel, 0);
  mj_objectVelocity(m, d, mjOBJ_SITE, object_site_, object_vel, 0);
  double euler[3];
  euler_xyz(d->site_xmat + 9 * object_site_, euler);

  // Gym's order: grip pos, object pos, object - grip, fingers, object euler, object linear
  // velocity relative to the grip, object angular velocity, grip velocity, finger
  // velocities; velocities times dt
  float* o = observation.data();
  auto put = [&o](double v) { *o++ = static_cast<float>(v); };
  for (int i = 0; i < 3; ++i) put(grip[i]);
  for (int i = 0; i < 3; ++i) put(object[i]);
  for (int i = 0; i < 3; ++i) put(object[i] - grip[i]);
  for (int i = 0; i < 2; ++i) put(d->qpos[finger_qpos_[i]]);
  for (int i = 0; i < 3; ++i) put(euler[i]);
  for (int i = 0; i < 3; ++i) put((object_vel[3 + i] - grip_vel[3 + i]) * dt_);
  for (int i = 0; i < 3; ++i) put(object_vel[i] * dt_);
  for (int i = 0; i < 3; ++i) put(grip_vel[3 + i] * dt_);
  for (int i = 0; i < 2; ++i) put(d->qvel[finger_dof_[i]] * dt_);
  // the goal parts: achieved (the object's position), then desired
  for (int i = 0; i < 3; ++i) put(object[i]);
  for (int i = 0; i < 3; ++i) put(goal_[i]);
}

}  // namespace xplore::mujoco
