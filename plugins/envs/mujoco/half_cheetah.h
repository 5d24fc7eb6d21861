// SPDX-License-Identifier: MIT
// mujoco/HalfCheetah-v2 and the sparse cheetah tasks: one planar cheetah (Gym's v2
// figures) under three reward functions, each sparse task in two definitions: Gym's
// timing (SparseHalfCheetah-v1, LocalMaxEscape-v1) and VIME's (the -v2 ids).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>

#include "cheetah_task.h"
#include "xplore/episode_guard.h"
#include "scene_renderer.h"
#include "sim.h"
#include "xplore/env.h"
#include "xplore/params.h"
#include "xplore/rng.h"

namespace xplore::mujoco {

// How a cheetah task is stepped and observed. gym: frame skip 5 (dt 0.05 s), 17 floats,
// the rewards read the torso's x (rootx). vime: rllab's cheetah as VIME defined
// SparseHalfCheetah: frame skip 1 (dt 0.01 s, so 500 steps are 5 s), 20 floats (the 17
// and the centre of mass of the whole body), the rewards read the centre of mass's x.
enum class CheetahTiming { gym, vime };

class HalfCheetah : public Env {
 public:
  struct Config {
    CheetahTask task = CheetahTask::run;
    CheetahTiming timing = CheetahTiming::gym;
    int max_episode_steps = 1000;
    double reset_noise_scale = 0.1;
    double goal_x = 5.0;     // SparseHalfCheetah only
    bool symmetric = false;  // SparseHalfCheetah only: reward |x| > goal_x
    std::string model_dir;   // empty: the folder beside the plugin
  };

  static constexpr int kActionDim = 6;
  static constexpr const char* kModelFile = "half_cheetah.xml";

  // The registered id of a task in a timing ("mujoco/HalfCheetah-v2", ...); run has
  // only the gym timing.
  static const char* id(CheetahTask task, CheetahTiming timing = CheetahTiming::gym);
  // Observation floats and physics steps per env step of a timing.
  static int observation_dim(CheetahTiming timing) { return timing == CheetahTiming::vime ? 20 : 17; }
  static int frame_skip(CheetahTiming timing) { return timing == CheetahTiming::vime ? 1 : 5; }
  // The parameters a manifest may set for a task, each bound to its Config field.
  static const ConfigSchema<Config>& config_schema(CheetahTask task);
  static ParamSchema schema(CheetahTask task) { return config_schema(task).schema(); }
  // Reads a Config for a task from parameters already validated against schema(task).
  static Config config_from(CheetahTask task, const Params& p) { return config_schema(task).read(p); }

  // Loads the model; the first reset without a seed behaves as seed 0.
  explicit HalfCheetah(Config config);

  const EnvSpec& spec() const override { return spec_; }
  void reset(std::optional<std::uint64_t> seed, std::span<float> observation) override;
  StepResult step(std::span<const float> action, std::span<float> observation) override;
  // Writes the whole state (physics, warm start, episode, random stream); always supported.
  bool save_state(ArchiveWriter& out) const override;
  // Restores what save_state wrote, all or nothing; the next step continues bit for bit.
  void load_state(const ArchiveReader& in) override;
  // x_max and x_min: the furthest the rewarded x (x()) has been forward and back this
  // episode, its start included.
  void measure_episode(std::span<double> out) const override;
  // Draws the scene offscreen (EGL): a camera that follows the torso from the side.
  bool render(int width, int height, Frame& frame) override;

  // The reward this task gives for an x after a step (run uses x_before and the action too).
  double reward(double x_before, double x_after, std::span<const float> action) const;
  // Places the cheetah in a given state inside a running episode (tests, demonstrations).
  void set_state(std::span<const double> qpos, std::span<const double> qvel);
  // The x the rewards read: the torso's (the root slide joint rootx) in the gym timing,
  // the whole body's centre of mass in the vime timing.
  double x() const { return config_.timing == CheetahTiming::vime ? centre_of_mass()[0] : torso_x(); }
  // The root slide joint rootx.
  double torso_x() const { return sim_.data()->qpos[0]; }
  // The centre of mass of the whole body for the current qpos (MuJoCo's subtree_com of
  // the torso, the root body: what rllab's get_body_com("torso") read).
  const mjtNum* centre_of_mass() const { return sim_.data()->subtree_com + 3 * torso_body_; }
  // The env step length in seconds (frame skip times the model timestep).
  double dt() const { return dt_; }
  const mjModel* model() const { return sim_.model(); }
  const mjData* data() const { return sim_.data(); }

 private:
  void write_observation(std::span<float> observation) const;
  // Brings positions and subtree centres of mass up to the current qpos (mj_step leaves
  // them at the start of its last substep).
  void update_positions();

  Config config_;
  EnvSpec spec_;
  Sim sim_;
  double dt_ = 0.05;
  int frame_skip_ = 5;
  int observation_dim_ = 17;
  int torso_body_ = 1;
  Rng rng_{0};
  EpisodeGuard episode_;
  double x_max_ = 0.0, x_min_ = 0.0;  // this episode's reach, for measure_episode
  std::unique_ptr<SceneRenderer> renderer_;  // made at the first render
};

}  // namespace xplore::mujoco
