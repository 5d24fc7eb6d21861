// SPDX-License-Identifier: MIT
// The cheetah tasks: Gym's HalfCheetah-v2 step, reset noise and observation, and the sparse
// rewards of VIME's SparseHalfCheetah and the QXplore paper's LocalMaxEscape, stepped in
// Gym's timing or in VIME's (frame skip 1, the centre of mass observed and rewarded).
#include "half_cheetah.h"

#include <algorithm>
#include <limits>

#include "cheetah_rewards.h"
#include "model_files.h"

namespace xplore::mujoco {

const char* HalfCheetah::id(CheetahTask task, CheetahTiming timing) {
  const bool vime = timing == CheetahTiming::vime;
  switch (task) {
    case CheetahTask::run: return "mujoco/HalfCheetah-v2";
    case CheetahTask::sparse: return vime ? "mujoco/SparseHalfCheetah-v2" : "mujoco/SparseHalfCheetah-v1";
    case CheetahTask::local_max_escape: return vime ? "mujoco/LocalMaxEscape-v2" : "mujoco/LocalMaxEscape-v1";
  }
  return "mujoco/HalfCheetah-v2";
}

const ConfigSchema<HalfCheetah::Config>& HalfCheetah::config_schema(CheetahTask task) {
  static const auto with_model_dir = [](CheetahTask t) {
    ConfigSchema<Config> s = cheetah_task_schema<Config>(t);
    s.add("model_dir", &Config::model_dir, "folder holding half_cheetah.xml (empty: mujoco_models beside the plugin)");
    return s;
  };
  static const ConfigSchema<Config> schemas[] = {with_model_dir(CheetahTask::run), with_model_dir(CheetahTask::sparse),
                                                 with_model_dir(CheetahTask::local_max_escape)};
  return schemas[static_cast<int>(task)];
}

HalfCheetah::HalfCheetah(Config config)
    : config_(std::move(config)),
      sim_(find_model(kModelFile, config_.model_dir)),
      episode_(id(config_.task, config_.timing)) {
  if (config_.task == CheetahTask::run && config_.timing == CheetahTiming::vime) {
    throw std::invalid_argument("HalfCheetah: the run task has only Gym's timing");
  }
  const mjModel* m = sim_.model();
  if (m->nq != 9 || m->nv != 9 || m->nu != kActionDim) {
    throw std::runtime_error(std::string(kModelFile) + ": expected nq 9, nv 9, nu 6; found nq " +
                             std::to_string(m->nq) + ", nv " + std::to_string(m->nv) + ", nu " +
                             std::to_string(m->nu));
  }
  frame_skip_ = frame_skip(config_.timing);
  observation_dim_ = observation_dim(config_.timing);
  dt_ = m->opt.timestep * frame_skip_;
  torso_body_ = sim_.id(mjOBJ_BODY, "torso");
  // Gym's Box(-inf, inf) observation; Xplore's boxes are bounded, so the float range
  const float big = std::numeric_limits<float>::max();
  spec_.observation = Space::box(observation_dim_, -big, big);
  spec_.action = Space::box(kActionDim, -1.0f, 1.0f);
  spec_.max_episode_steps = config_.max_episode_steps;
  spec_.episode_measures = {"x_max", "x_min"};
}

void HalfCheetah::reset(std::optional<std::uint64_t> seed, std::span<float> observation) {
  episode_.check_size("observation buffer", observation.size(), static_cast<std::size_t>(observation_dim_));
  if (seed) rng_ = Rng(*seed);
  const mjModel* m = sim_.model();
  mjData* d = sim_.data();
  sim_.reset();
  // Gym's start: qpos0 + U(-s, s) per coordinate, then qvel = s * N(0, 1)
  const auto s = static_cast<float>(config_.reset_noise_scale);
  for (int i = 0; i < m->nq; ++i) d->qpos[i] = m->qpos0[i] + rng_.uniform(-s, s);
  for (int i = 0; i < m->nv; ++i) d->qvel[i] = s * rng_.normal();
  mj_forward(m, d);
  x_max_ = x_min_ = x();
  episode_.begin();
  write_observation(observation);
}

StepResult HalfCheetah::step(std::span<const float> action, std::span<float> observation) {
  episode_.check_step(action, kActionDim, observation, observation_dim_);
  episode_.check_finite(action);
  const mjModel* m = sim_.model();
  mjData* d = sim_.data();

  // actions outside the box are clipped, for the motors and for the control cost alike
  std::array<float, kActionDim> a;
  for (int i = 0; i < kActionDim; ++i) {
    a[i] = std::clamp(action[i], -1.0f, 1.0f);
    d->ctrl[i] = a[i];
  }
  const double x_before = x();
  for (int k = 0; k < frame_skip_; ++k) mj_step(m, d);
  if (config_.timing == CheetahTiming::vime) update_positions();

  StepResult r;
  const double x_after = x();
  r.reward = static_cast<float>(reward(x_before, x_after, a));
  x_max_ = std::max(x_max_, x_after);
  x_min_ = std::min(x_min_, x_after);
  r.truncated = episode_.count_step(config_.max_episode_steps);
  episode_.end_if(r.truncated);
  write_observation(observation);
  return r;
}

bool HalfCheetah::save_state(ArchiveWriter& out) const {
  episode_.save(out);
  out.put_rng("rng", rng_);
  out.put_f64("x_max", x_max_);
  out.put_f64("x_min", x_min_);
  sim_.save(out);
  return true;
}

void HalfCheetah::load_state(const ArchiveReader& in) {
  // read everything before changing anything, so a bad archive leaves the env as it was
  EpisodeGuard episode = episode_;
  episode.load(in);
  Rng rng;
  in.get_rng("rng", rng);
  // states saved before the env measured its episodes: the reach starts from here
  const bool measured = in.has("x_max");
  const double x_max = measured ? in.get_f64("x_max") : 0.0, x_min = measured ? in.get_f64("x_min") : 0.0;
  sim_.load(in);
  episode_ = std::move(episode);
  rng_ = rng;
  x_max_ = measured ? x_max : x();
  x_min_ = measured ? x_min : x();
}

void HalfCheetah::measure_episode(std::span<double> out) const {
  episode_.check_size("measure buffer", out.size(), 2);
  out[0] = x_max_;
  out[1] = x_min_;
}

bool HalfCheetah::render(int width, int height, Frame& frame) {
  if (!renderer_) {
    CameraView view;
    view.track_body = sim_.id(mjOBJ_BODY, "torso");
    view.lookat[2] = 0.4;
    view.distance = 4.0;
    view.azimuth = 90;
    view.elevation = -15;
    renderer_ = std::make_unique<SceneRenderer>(sim_.model(), view);
  }
  renderer_->render(sim_.data(), width, height, {}, frame);
  return true;
}

double HalfCheetah::reward(double x_before, double x_after, std::span<const float> action) const {
  switch (config_.task) {
    case CheetahTask::run: return run_reward(x_before, x_after, dt_, action);
    case CheetahTask::sparse: return sparse_reward(x_after, config_.goal_x, config_.symmetric);
    case CheetahTask::local_max_escape: return local_max_escape_reward(x_after);
  }
  return 0.0;
}

void HalfCheetah::set_state(std::span<const double> qpos, std::span<const double> qvel) {
  episode_.check_running("set_state()");
  const mjModel* m = sim_.model();
  episode_.check_size("qpos", qpos.size(), static_cast<std::size_t>(m->nq));
  episode_.check_size("qvel", qvel.size(), static_cast<std::size_t>(m->nv));
  mjData* d = sim_.data();
  std::copy(qpos.begin(), qpos.end(), d->qpos);
  std::copy(qvel.begin(), qvel.end(), d->qvel);
  mj_forward(m, d);
}

void HalfCheetah::update_positions() {
  mj_kinematics(sim_.model(), sim_.data());
  mj_comPos(sim_.model(), sim_.data());
}

void HalfCheetah::write_observation(std::span<float> observation) const {
  // qpos without rootx (8 values), then all 9 velocities
  const mjData* d = sim_.data();
  for (int i = 1; i < 9; ++i) observation[i - 1] = static_cast<float>(d->qpos[i]);
  for (int i = 0; i < 9; ++i) observation[8 + i] = static_cast<float>(d->qvel[i]);
  // VIME's three more: the centre of mass of the whole body
  if (config_.timing == CheetahTiming::vime) {
    for (int i = 0; i < 3; ++i) observation[17 + i] = static_cast<float>(centre_of_mass()[i]);
  }
}

}  // namespace xplore::mujoco
