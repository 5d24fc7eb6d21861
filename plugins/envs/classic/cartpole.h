// SPDX-License-Identifier: MIT
// classic/CartPole-v1: balance a pole on a cart by pushing it left or right (Gym's task).
#pragma once

#include <cstdint>
#include <numbers>
#include <optional>
#include <span>

#include "env_state.h"
#include "xplore/config_schema.h"
#include "xplore/env.h"
#include "xplore/params.h"
#include "xplore/rng.h"

namespace xplore::classic {

class CartPole : public Env {
 public:
  struct Config {
    int max_episode_steps = 500;
  };

  // Physical constants of Gym's CartPole-v1.
  static constexpr double kGravity = 9.8;
  static constexpr double kCartMass = 1.0;
  static constexpr double kPoleMass = 0.1;
  static constexpr double kTotalMass = kCartMass + kPoleMass;
  static constexpr double kHalfLength = 0.5;  // half the pole's length ("length" in Gym)
  static constexpr double kPoleMassLength = kPoleMass * kHalfLength;
  static constexpr double kForce = 10.0;
  static constexpr double kTau = 0.02;  // seconds per step
  // The episode ends when the pole leans more than 12 degrees or the cart leaves +-2.4.
  static constexpr double kThetaThreshold = 12.0 * 2.0 * std::numbers::pi / 360.0;
  static constexpr double kXThreshold = 2.4;

  // The parameters a manifest may set for this env, each bound to its Config field.
  static const ConfigSchema<Config>& config_schema();
  static ParamSchema schema() { return config_schema().schema(); }
  // Reads a Config from parameters already validated against schema().
  static Config config_from(const Params& p) { return config_schema().read(p); }

  // Builds the env; the first reset without a seed behaves as seed 0.
  explicit CartPole(Config config);

  const EnvSpec& spec() const override { return spec_; }
  void reset(std::optional<std::uint64_t> seed, std::span<float> observation) override;
  StepResult step(std::span<const float> action, std::span<float> observation) override;

  // Places the cart and pole in a given state inside a running episode (tests, demonstrations).
  void set_state(double x, double x_dot, double theta, double theta_dot);
  // The cart's position in metres (0 is the centre of the track).
  double x() const { return x_; }
  // The cart's velocity in metres per second.
  double x_dot() const { return x_dot_; }
  // The pole's angle from upright in radians (positive leans right).
  double theta() const { return theta_; }
  // The pole's angular velocity in radians per second.
  double theta_dot() const { return theta_dot_; }

  // Mid-episode state for exact checkpoints.
  bool save_state(ArchiveWriter& out) const override {
    save_env_state(out, rng_, episode_, {{"x", x_}, {"x_dot", x_dot_}, {"theta", theta_}, {"theta_dot", theta_dot_}});
    return true;
  }
  void load_state(const ArchiveReader& in) override {
    load_env_state(in, rng_, episode_, {{"x", &x_}, {"x_dot", &x_dot_}, {"theta", &theta_}, {"theta_dot", &theta_dot_}});
  }

 private:
  void write_observation(std::span<float> observation) const;

  Config config_;
  EnvSpec spec_;
  Rng rng_{0};
  EpisodeGuard episode_{"classic/CartPole-v1"};
  double x_ = 0.0;
  double x_dot_ = 0.0;
  double theta_ = 0.0;
  double theta_dot_ = 0.0;
};

}  // namespace xplore::classic
