// SPDX-License-Identifier: MIT
// classic/CartPole-v1: Gym's cart-pole dynamics (explicit Euler), termination and start state.
#include "cartpole.h"

#include <cmath>
#include <limits>
#include <string>

namespace xplore::classic {

const ConfigSchema<CartPole::Config>& CartPole::config_schema() {
  static const ConfigSchema<Config> schema = [] {
    ConfigSchema<Config> s;
    s.add("max_episode_steps", &Config::max_episode_steps, "steps after which the episode is truncated").at_least(1);
    return s;
  }();
  return schema;
}

CartPole::CartPole(Config config) : config_(config) {
  // Gym's bounds: twice the termination thresholds, and float32's largest value for the
  // velocities (Gym writes np.finfo(np.float32).max; Xplore's boxes must be finite)
  const float big = std::numeric_limits<float>::max();
  const auto x_bound = static_cast<float>(2.0 * kXThreshold);
  const auto theta_bound = static_cast<float>(2.0 * kThetaThreshold);
  spec_.observation = Space::box({-x_bound, -big, -theta_bound, -big}, {x_bound, big, theta_bound, big});
  spec_.action = Space::discrete(2);
  spec_.max_episode_steps = config_.max_episode_steps;
}

void CartPole::reset(std::optional<std::uint64_t> seed, std::span<float> observation) {
  episode_.check_size("observation buffer", observation.size(), 4);
  reseed(rng_, seed);
  // start: every state component ~ U(-0.05, 0.05)
  x_ = uniform_double(rng_, -0.05, 0.05);
  x_dot_ = uniform_double(rng_, -0.05, 0.05);
  theta_ = uniform_double(rng_, -0.05, 0.05);
  theta_dot_ = uniform_double(rng_, -0.05, 0.05);
  episode_.begin();
  write_observation(observation);
}

StepResult CartPole::step(std::span<const float> action, std::span<float> observation) {
  episode_.check_step(action, 1, observation, 4);
  if (!spec_.action.contains(action)) {
    throw EnvUsageError(episode_.env_id() + ": action must be 0 (push left) or 1 (push right), found " +
                        std::to_string(action[0]));
  }
  const double force = action[0] == 1.0f ? kForce : -kForce;

  // accelerations of the cart and the pole (Gym's equations, after Florian's derivation)
  const double cos_theta = std::cos(theta_);
  const double sin_theta = std::sin(theta_);
  const double temp = (force + kPoleMassLength * theta_dot_ * theta_dot_ * sin_theta) / kTotalMass;
  const double theta_acc = (kGravity * sin_theta - cos_theta * temp) /
                           (kHalfLength * (4.0 / 3.0 - kPoleMass * cos_theta * cos_theta / kTotalMass));
  const double x_acc = temp - kPoleMassLength * theta_acc * cos_theta / kTotalMass;

  // explicit Euler: positions move with the old velocities
  x_ += kTau * x_dot_;
  x_dot_ += kTau * x_acc;
  theta_ += kTau * theta_dot_;
  theta_dot_ += kTau * theta_acc;

  StepResult r;
  r.terminated = x_ < -kXThreshold || x_ > kXThreshold || theta_ < -kThetaThreshold || theta_ > kThetaThreshold;
  // one point for every step, the one that ends the episode included (Gym's rule)
  r.reward = 1.0f;
  r.truncated = episode_.count_step(config_.max_episode_steps);
  episode_.end_if(r.terminated || r.truncated);
  write_observation(observation);
  return r;
}

void CartPole::set_state(double x, double x_dot, double theta, double theta_dot) {
  episode_.check_running("set_state()");
  x_ = x;
  x_dot_ = x_dot;
  theta_ = theta;
  theta_dot_ = theta_dot;
}

void CartPole::write_observation(std::span<float> observation) const {
  observation[0] = static_cast<float>(x_);
  observation[1] = static_cast<float>(x_dot_);
  observation[2] = static_cast<float>(theta_);
  observation[3] = static_cast<float>(theta_dot_);
}

}  // namespace xplore::classic
