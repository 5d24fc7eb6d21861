// SPDX-License-Identifier: MIT
// bullet/HalfCheetah-v2, bullet/SparseHalfCheetah-v1 and bullet/LocalMaxEscape-v1: the
// MuJoCo plugin's planar cheetah tasks (same spaces, rewards, parameters and episode
// rules) on Bullet 3.24's btMultiBody, built from the same figures (cheetah_figures.h).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "../mujoco/cheetah_task.h"
#include "xplore/episode_guard.h"
#include "xplore/env.h"
#include "xplore/params.h"
#include "xplore/rng.h"

namespace xplore::bullet {

// the MuJoCo cheetah's tasks and parameters (engine-free, cheetah_task.h)
using mujoco::CheetahTask;
using mujoco::cheetah_task_schema;

class BulletCheetah : public Env {
 public:
  struct Config {
    CheetahTask task = CheetahTask::run;
    int max_episode_steps = 1000;
    double reset_noise_scale = 0.1;
    double goal_x = 5.0;     // SparseHalfCheetah only
    bool symmetric = false;  // SparseHalfCheetah only: reward |x| > goal_x
  };

  static constexpr int kObservationDim = 17;
  static constexpr int kActionDim = 6;
  static constexpr int kNq = 9;  // rootx, rootz, rooty, then the six leg joints (MuJoCo's qpos order)

  // The registered id of a task ("bullet/HalfCheetah-v2", ...).
  static const char* id(CheetahTask task);
  // The parameters a manifest may set for a task: the MuJoCo tasks' (model_dir must be
  // empty), each bound to its Config field.
  static const ConfigSchema<Config>& config_schema(CheetahTask task);
  static ParamSchema schema(CheetahTask task) { return config_schema(task).schema(); }
  static Config config_from(CheetahTask task, const Params& p);

  explicit BulletCheetah(Config config);
  ~BulletCheetah() override;

  const EnvSpec& spec() const override { return spec_; }
  void reset(std::optional<std::uint64_t> seed, std::span<float> observation) override;
  StepResult step(std::span<const float> action, std::span<float> observation) override;
  // Writes the episode guard, the random stream, the episode's start state, the clipped
  // actions since then and the current joint state; always supported.
  bool save_state(ArchiveWriter& out) const override;
  // Rebuilds the world, replays the episode from its start state, and checks the result
  // against the saved joint state: the next step continues bit for bit (see README.md).
  void load_state(const ArchiveReader& in) override;
  // x_max and x_min: the furthest the torso's x has been forward and back this episode,
  // its start included (as the MuJoCo cheetah measures them).
  void measure_episode(std::span<double> out) const override;
  // Draws a side view in software (no GL): the capsules over a striped floor, a camera
  // that follows the torso's x at a fixed height.
  bool render(int width, int height, Frame& frame) override;

  double reward(double x_before, double x_after, std::span<const float> action) const;
  // Places the cheetah in a given state inside a running episode (tests): the world is
  // rebuilt there, so contact caches start empty and the replay origin moves to this state.
  void set_state(std::span<const double> qpos, std::span<const double> qvel);
  // MuJoCo's qpos and qvel: rootx, rootz, rooty, bthigh ... ffoot.
  std::array<double, kNq> qpos() const;
  std::array<double, kNq> qvel() const;
  // The torso's x (rootx), what every reward reads; its height is 0.7 + rootz.
  double x() const;
  double torso_height() const;
  // World centre of mass of body b (0 torso, 1..6 the segments), for the model checks.
  std::array<double, 3> body_com(int b) const;
  int contact_points() const;
  double dt() const { return kDt; }
  static constexpr double kDt = 0.05;

 private:
  struct World;
  void build_world(std::span<const double> qpos, std::span<const double> qvel);
  void substeps(std::span<const float> action);
  void write_observation(std::span<float> observation) const;

  Config config_;
  EnvSpec spec_;
  std::unique_ptr<World> world_;
  Rng rng_{0};
  EpisodeGuard episode_;
  std::array<double, kNq> start_qpos_{}, start_qvel_{};
  std::vector<float> actions_;  // the clipped actions since start_*: the replay log
  double x_max_ = 0.0, x_min_ = 0.0;  // this episode's reach, for measure_episode
};

}  // namespace xplore::bullet
