// SPDX-License-Identifier: MIT
// mujoco/FetchPush-v1, mujoco/FetchSlide-v1 and mujoco/FetchPickAndPlace-v1: Gym's v1
// Fetch goal tasks on a gripper of primitives driven through a mocap weld.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>

#include "xplore/config_schema.h"
#include "xplore/episode_guard.h"
#include "scene_renderer.h"
#include "sim.h"
#include "xplore/env.h"
#include "xplore/params.h"
#include "xplore/rng.h"

namespace xplore::mujoco {

enum class FetchTask { push, slide, pick_and_place };

using Vec3 = std::array<double, 3>;

// The fixed figures of one task (REFERENCE.md section 6) plus our own gripper's start.
struct FetchFigures {
  const char* id;
  const char* model_file;
  bool block_gripper;      // fingers held shut, action[3] ignored
  Vec3 home;               // the grip point at the start of every episode
  double object_height;    // the object's resting centre height on the table
  double obj_range;
  double target_range;
  Vec3 target_offset;
  bool target_in_the_air;  // half the goals lifted by U(0, 0.45)
  Vec3 workspace_low;      // the mocap target is clamped to this box
  Vec3 workspace_high;
};

class Fetch : public Env {
 public:
  struct Config {
    FetchTask task = FetchTask::push;
    int max_episode_steps = 50;
    bool dense = false;  // reward -d instead of -(d > threshold)
    double distance_threshold = 0.05;
    std::string model_dir;  // empty: the folder beside the plugin
  };

  static constexpr int kObservationDim = 25;
  static constexpr int kGoalDim = 3;
  static constexpr int kAchievedOffset = 25;
  static constexpr int kDesiredOffset = 28;
  static constexpr int kFlatDim = 31;
  static constexpr int kActionDim = 4;
  static constexpr int kSubsteps = 20;
  static constexpr double kMaxMove = 0.05;  // metres of mocap travel per unit of action

  // The figures of a task.
  static const FetchFigures& figures(FetchTask task);
  // The parameters a manifest may set for a task, each bound to its Config field.
  static const ConfigSchema<Config>& config_schema(FetchTask task);
  static ParamSchema schema(FetchTask task) { return config_schema(task).schema(); }
  // Reads a Config for a task from parameters already validated against schema(task).
  static Config config_from(FetchTask task, const Params& p) { return config_schema(task).read(p); }

  // Loads the task's model; the first reset without a seed behaves as seed 0.
  explicit Fetch(Config config);

  const EnvSpec& spec() const override { return spec_; }
  void reset(std::optional<std::uint64_t> seed, std::span<float> observation) override;
  StepResult step(std::span<const float> action, std::span<float> observation) override;
  // Writes the whole state (physics, warm start, episode, goal, random stream); always supported.
  bool save_state(ArchiveWriter& out) const override;
  // Restores what save_state wrote, all or nothing; the next step continues bit for bit.
  void load_state(const ArchiveReader& in) override;
  // Draws the scene offscreen (EGL): the table from the front left, the goal as a green sphere.
  bool render(int width, int height, Frame& frame) override;
  float compute_reward(std::span<const float> achieved, std::span<const float> desired) const override;
  // object_moved: the furthest the object has been from where it started this episode;
  // grip_object_min: the closest the grip point has come to the object; goal_distance: the
  // object's distance from the goal now (at an episode's end, where it ended); metres.
  // object_dropped: 1 when the object's centre is below the table top now (it fell off), else 0.
  void measure_episode(std::span<double> out) const override;

  // The goal of the running episode.
  const Vec3& goal() const { return goal_; }
  // The env step length in seconds (substeps times the model timestep).
  double dt() const { return dt_; }
  const mjModel* model() const { return sim_.model(); }
  const mjData* data() const { return sim_.data(); }

 private:
  void write_observation(std::span<float> observation) const;
  // Brings the episode's measures up to the current state (object_start_ set).
  void update_measures();

  Config config_;
  const FetchFigures& figures_;
  EnvSpec spec_;
  Sim sim_;
  double dt_ = 0.04;
  Rng rng_{0};
  EpisodeGuard episode_;
  std::unique_ptr<SceneRenderer> renderer_;  // made at the first render
  Vec3 goal_{};
  // the episode's measures: where the object started, and measure_episode's three figures
  Vec3 object_start_{};
  std::array<double, 4> measures_{};
  // addresses in the model, looked up once
  int grip_site_ = 0, object_site_ = 0, mocap_ = 0;
  int grip_qpos_ = 0, object_qpos_ = 0;
  std::array<int, 2> finger_qpos_{}, finger_dof_{}, finger_actuator_{};
};

}  // namespace xplore::mujoco
