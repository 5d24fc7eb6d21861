// SPDX-License-Identifier: MIT
// classic/MountainCarContinuous-v0: drive an underpowered car up a hill (Gym's task).
#pragma once

#include <cstdint>
#include <optional>
#include <span>

#include "env_state.h"
#include "xplore/config_schema.h"
#include "xplore/env.h"
#include "xplore/params.h"
#include "xplore/rng.h"

namespace xplore::classic {

class MountainCarContinuous : public Env {
 public:
  struct Config {
    double goal_velocity = 0.0;
    int max_episode_steps = 999;
  };

  // Constants of Gym's MountainCarContinuous-v0.
  static constexpr double kMinPosition = -1.2;
  static constexpr double kMaxPosition = 0.6;
  static constexpr double kMaxSpeed = 0.07;
  static constexpr double kGoalPosition = 0.45;
  static constexpr double kPower = 0.0015;
  static constexpr double kGoalReward = 100.0;

  // The parameters a manifest may set for this env, each bound to its Config field.
  static const ConfigSchema<Config>& config_schema();
  static ParamSchema schema() { return config_schema().schema(); }
  // Reads a Config from parameters already validated against schema().
  static Config config_from(const Params& p) { return config_schema().read(p); }

  // Builds the env; the first reset without a seed behaves as seed 0.
  explicit MountainCarContinuous(Config config);

  const EnvSpec& spec() const override { return spec_; }
  void reset(std::optional<std::uint64_t> seed, std::span<float> observation) override;
  StepResult step(std::span<const float> action, std::span<float> observation) override;

  // Places the car in a given state inside a running episode (tests, demonstrations).
  void set_state(double position, double velocity);
  // The car's position along the track.
  double position() const { return position_; }
  // The car's velocity.
  double velocity() const { return velocity_; }

  // Mid-episode state for exact checkpoints.
  bool save_state(ArchiveWriter& out) const override {
    save_env_state(out, rng_, episode_, {{"position", position_}, {"velocity", velocity_}, {"x_max", x_max_}});
    return true;
  }
  void load_state(const ArchiveReader& in) override;
  // x_max: the furthest right the car has been this episode, its start included (the goal
  // is at 0.45).
  void measure_episode(std::span<double> out) const override;

 private:
  void write_observation(std::span<float> observation) const;

  Config config_;
  EnvSpec spec_;
  Rng rng_{0};
  EpisodeGuard episode_{"classic/MountainCarContinuous-v0"};
  double position_ = 0.0;
  double velocity_ = 0.0;
  double x_max_ = 0.0;  // this episode's reach, for measure_episode
};

}  // namespace xplore::classic
