// SPDX-License-Identifier: MIT
// classic/Pendulum-v1: swing a pendulum upright and hold it there (Gym's Pendulum-v1).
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

class Pendulum : public Env {
 public:
  struct Config {
    double gravity = 10.0;
    int max_episode_steps = 200;
  };

  // Physical constants of Gym's Pendulum-v1.
  static constexpr double kMass = 1.0;
  static constexpr double kLength = 1.0;
  static constexpr double kDt = 0.05;
  static constexpr double kMaxSpeed = 8.0;
  static constexpr double kMaxTorque = 2.0;

  // The parameters a manifest may set for this env, each bound to its Config field.
  static const ConfigSchema<Config>& config_schema();
  static ParamSchema schema() { return config_schema().schema(); }
  // Reads a Config from parameters already validated against schema().
  static Config config_from(const Params& p) { return config_schema().read(p); }

  // Builds the env; the first reset without a seed behaves as seed 0.
  explicit Pendulum(Config config);

  const EnvSpec& spec() const override { return spec_; }
  void reset(std::optional<std::uint64_t> seed, std::span<float> observation) override;
  StepResult step(std::span<const float> action, std::span<float> observation) override;

  // Places the pendulum in a given state inside a running episode (tests, demonstrations).
  void set_state(double theta, double theta_dot);
  // The angle in radians (0 is upright), not wrapped.
  double theta() const { return theta_; }
  // The angular velocity in radians per second.
  double theta_dot() const { return theta_dot_; }

  // Wraps an angle into [-pi, pi), as Gym's angle_normalize does.
  static double normalize_angle(double x);

  // Mid-episode state for exact checkpoints.
  bool save_state(ArchiveWriter& out) const override {
    save_env_state(out, rng_, episode_, {{"theta", theta_}, {"theta_dot", theta_dot_}});
    return true;
  }
  void load_state(const ArchiveReader& in) override {
    load_env_state(in, rng_, episode_, {{"theta", &theta_}, {"theta_dot", &theta_dot_}});
  }

 private:
  void write_observation(std::span<float> observation) const;

  Config config_;
  EnvSpec spec_;
  Rng rng_{0};
  EpisodeGuard episode_{"classic/Pendulum-v1"};
  double theta_ = 0.0;
  double theta_dot_ = 0.0;
};

}  // namespace xplore::classic
