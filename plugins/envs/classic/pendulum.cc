// SPDX-License-Identifier: MIT
// classic/Pendulum-v1: Gym's pendulum dynamics, reward and start distribution.
#include "pendulum.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace xplore::classic {

const ConfigSchema<Pendulum::Config>& Pendulum::config_schema() {
  static const ConfigSchema<Config> schema = [] {
    ConfigSchema<Config> s;
    s.add("g", &Config::gravity, "gravitational acceleration in m/s^2 (Gym's default is 10)").range(0.0, 100.0);
    s.add("max_episode_steps", &Config::max_episode_steps, "steps after which the episode is truncated").at_least(1);
    return s;
  }();
  return schema;
}

Pendulum::Pendulum(Config config) : config_(config) {
  spec_.observation = Space::box({-1.0f, -1.0f, -static_cast<float>(kMaxSpeed)},
                                 {1.0f, 1.0f, static_cast<float>(kMaxSpeed)});
  spec_.action = Space::box(1, -static_cast<float>(kMaxTorque), static_cast<float>(kMaxTorque));
  spec_.max_episode_steps = config_.max_episode_steps;
}

double Pendulum::normalize_angle(double x) {
  // floor-based modulo, like Python's %, so the result is never below -pi
  constexpr double two_pi = 2.0 * std::numbers::pi;
  const double shifted = x + std::numbers::pi;
  return shifted - two_pi * std::floor(shifted / two_pi) - std::numbers::pi;
}

void Pendulum::reset(std::optional<std::uint64_t> seed, std::span<float> observation) {
  episode_.check_size("observation buffer", observation.size(), 3);
  reseed(rng_, seed);
  // start: theta ~ U(-pi, pi), theta_dot ~ U(-1, 1)
  theta_ = uniform_double(rng_, -std::numbers::pi, std::numbers::pi);
  theta_dot_ = uniform_double(rng_, -1.0, 1.0);
  episode_.begin();
  write_observation(observation);
}

StepResult Pendulum::step(std::span<const float> action, std::span<float> observation) {
  episode_.check_step(action, 1, observation, 3);
  episode_.check_finite(action);

  const double torque = std::clamp(static_cast<double>(action[0]), -kMaxTorque, kMaxTorque);

  // the cost is taken on the state before the update, as in Gym
  const double angle = normalize_angle(theta_);
  const double cost = angle * angle + 0.1 * theta_dot_ * theta_dot_ + 0.001 * torque * torque;

  // semi-implicit Euler: velocity first (clipped), then the angle with the new velocity
  const double g = config_.gravity;
  const double angular_accel =
      3.0 * g / (2.0 * kLength) * std::sin(theta_) + 3.0 / (kMass * kLength * kLength) * torque;
  theta_dot_ = std::clamp(theta_dot_ + angular_accel * kDt, -kMaxSpeed, kMaxSpeed);
  theta_ = theta_ + theta_dot_ * kDt;

  StepResult r;
  r.reward = static_cast<float>(-cost);
  r.terminated = false;
  r.truncated = episode_.count_step(config_.max_episode_steps);
  episode_.end_if(r.truncated);
  write_observation(observation);
  return r;
}

void Pendulum::set_state(double theta, double theta_dot) {
  episode_.check_running("set_state()");
  theta_ = theta;
  theta_dot_ = std::clamp(theta_dot, -kMaxSpeed, kMaxSpeed);
}

void Pendulum::write_observation(std::span<float> observation) const {
  observation[0] = static_cast<float>(std::cos(theta_));
  observation[1] = static_cast<float>(std::sin(theta_));
  observation[2] = static_cast<float>(theta_dot_);
}

}  // namespace xplore::classic
