// mujoco/HalfCheetah-v2, mujoco/SparseHalfCheetah-v1 and mujoco/LocalMaxEscape-v1: one
// planar cheetah (Gym's v2 figures) under three reward functions.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>

#include "cheetah_task.h"
#include "episode.h"
#include "scene_renderer.h"
#include "sim.h"
#include "xplore/env.h"
#include "xplore/params.h"
#include "xplore/rng.h"

namespace xplore::mujoco {


class HalfCheetah : public Env {
 public:
  struct Config {
    CheetahTask task = CheetahTask::run;
    int max_episode_steps = 1000;
    double reset_noise_scale = 0.1;
    double goal_x = 5.0;     // SparseHalfCheetah only
    bool symmetric = false;  // SparseHalfCheetah only: reward |x| > goal_x
    std::string model_dir;   // empty: the folder beside the plugin
  };

  static constexpr int kObservationDim = 17;
  static constexpr int kActionDim = 6;
  static constexpr int kFrameSkip = 5;
  static constexpr const char* kModelFile = "half_cheetah.xml";

  // The registered id of a task ("mujoco/HalfCheetah-v2", ...).
  static const char* id(CheetahTask task);
  // The parameters a manifest may set for a task.
  static ParamSchema schema(CheetahTask task);
  // Reads a Config for a task from parameters already validated against schema(task).
  static Config config_from(CheetahTask task, const Params& p);

  // Loads the model; the first reset without a seed behaves as seed 0.
  explicit HalfCheetah(Config config);

  const EnvSpec& spec() const override { return spec_; }
  void reset(std::optional<std::uint64_t> seed, std::span<float> observation) override;
  StepResult step(std::span<const float> action, std::span<float> observation) override;
  // Writes the whole state (physics, warm start, episode, random stream); always supported.
  bool save_state(ArchiveWriter& out) const override;
  // Restores what save_state wrote, all or nothing; the next step continues bit for bit.
  void load_state(const ArchiveReader& in) override;
  // Draws the scene offscreen (EGL): a camera that follows the torso from the side.
  bool render(int width, int height, Frame& frame) override;

  // The reward this task gives for a torso x after a step (run uses x_before and the action too).
  double reward(double x_before, double x_after, std::span<const float> action) const;
  // Places the cheetah in a given state inside a running episode (tests, demonstrations).
  void set_state(std::span<const double> qpos, std::span<const double> qvel);
  // The torso's x: the root slide joint rootx, which is what every reward reads.
  double x() const { return sim_.data()->qpos[0]; }
  // The env step length in seconds (frame skip times the model timestep).
  double dt() const { return dt_; }
  const mjModel* model() const { return sim_.model(); }
  const mjData* data() const { return sim_.data(); }

 private:
  void write_observation(std::span<float> observation) const;

  Config config_;
  EnvSpec spec_;
  Sim sim_;
  double dt_ = 0.05;
  Rng rng_{0};
  EpisodeGuard episode_;
  std::unique_ptr<SceneRenderer> renderer_;  // made at the first render
};

}  // namespace xplore::mujoco
