// SPDX-License-Identifier: MIT
// classic/MountainCarContinuous-v0: Gym's car-on-a-hill dynamics, goal bonus and action cost.
#include "mountain_car_continuous.h"

#include <algorithm>
#include <cmath>

namespace xplore::classic {

const ConfigSchema<MountainCarContinuous::Config>& MountainCarContinuous::config_schema() {
  static const ConfigSchema<Config> schema = [] {
    ConfigSchema<Config> s;
    s.add("goal_velocity", &Config::goal_velocity, "the car must reach the goal at least this fast (Gym's default 0)")
        .range(0.0, kMaxSpeed);
    s.add("max_episode_steps", &Config::max_episode_steps, "steps after which the episode is truncated").at_least(1);
    return s;
  }();
  return schema;
}

MountainCarContinuous::MountainCarContinuous(Config config) : config_(config) {
  spec_.observation = Space::box({static_cast<float>(kMinPosition), -static_cast<float>(kMaxSpeed)},
                                 {static_cast<float>(kMaxPosition), static_cast<float>(kMaxSpeed)});
  spec_.action = Space::box(1, -1.0f, 1.0f);
  spec_.max_episode_steps = config_.max_episode_steps;
  spec_.episode_measures = {"x_max"};
}

void MountainCarContinuous::reset(std::optional<std::uint64_t> seed, std::span<float> observation) {
  episode_.check_size("observation buffer", observation.size(), 2);
  reseed(rng_, seed);
  // start: position ~ U(-0.6, -0.4), at rest
  position_ = uniform_double(rng_, -0.6, -0.4);
  velocity_ = 0.0;
  x_max_ = position_;
  episode_.begin();
  write_observation(observation);
}

StepResult MountainCarContinuous::step(std::span<const float> action, std::span<float> observation) {
  episode_.check_step(action, 1, observation, 2);
  episode_.check_finite(action);

  // Gymnasium's arithmetic, step for step, under NumPy 2's rules for scalars (NEP 50: a
  // Python float meeting a float32 takes float32). Its state is float64 right after reset
  // (np.array of a Python float) and float32 from the first step on, so the first step
  // computes in double and every later one in float; every step ends rounding the state to
  // float32. The force term is float32 when the action is inside [-1, 1] (max/min return
  // the float32 action itself) and double when it was clipped (they return the Python bound).
  const float a = action[0];
  const bool clipped = a < -1.0f || a > 1.0f;
  const bool float_state = episode_.steps() > 0;
  const double slope = 0.0025 * std::cos(float_state ? static_cast<double>(3.0f * static_cast<float>(position_))
                                                     : 3.0 * position_);
  const double dv = clipped ? (a < 0 ? -1.0 : 1.0) * kPower - slope
                            : static_cast<double>(a * static_cast<float>(kPower) - static_cast<float>(slope));
  double velocity, position;
  if (float_state) {
    constexpr float max_speed = static_cast<float>(kMaxSpeed);
    float v = static_cast<float>(velocity_) + static_cast<float>(dv);
    v = std::clamp(v, -max_speed, max_speed);
    float x = static_cast<float>(position_) + v;
    x = std::clamp(x, static_cast<float>(kMinPosition), static_cast<float>(kMaxPosition));
    if (x == static_cast<float>(kMinPosition) && v < 0.0f) v = 0.0f;
    velocity = v;
    position = x;
  } else {
    velocity = std::clamp(velocity_ + dv, -kMaxSpeed, kMaxSpeed);
    position = std::clamp(position_ + velocity, kMinPosition, kMaxPosition);
    if (position == kMinPosition && velocity < 0.0) velocity = 0.0;
  }
  // the goal test, in the state's precision (float32 against the bounds rounded to float32)
  const bool at_goal = float_state ? static_cast<float>(position) >= static_cast<float>(kGoalPosition) &&
                                         static_cast<float>(velocity) >= static_cast<float>(config_.goal_velocity)
                                   : position >= kGoalPosition && velocity >= config_.goal_velocity;
  position_ = static_cast<float>(position);
  velocity_ = static_cast<float>(velocity);
  x_max_ = std::max(x_max_, position_);

  StepResult r;
  r.terminated = at_goal;
  // Gym charges the action as given, before clipping
  double reward = r.terminated ? kGoalReward : 0.0;
  reward -= 0.1 * (static_cast<double>(a) * static_cast<double>(a));
  r.reward = static_cast<float>(reward);
  r.truncated = episode_.count_step(config_.max_episode_steps);
  r.is_success = r.terminated ? 1.0f : 0.0f;
  episode_.end_if(r.terminated || r.truncated);
  write_observation(observation);
  return r;
}

void MountainCarContinuous::set_state(double position, double velocity) {
  episode_.check_running("set_state()");
  position_ = std::clamp(position, kMinPosition, kMaxPosition);
  velocity_ = std::clamp(velocity, -kMaxSpeed, kMaxSpeed);
  x_max_ = std::max(x_max_, position_);
}

void MountainCarContinuous::load_state(const ArchiveReader& in) {
  // states saved before the env measured its episodes have no x_max: the reach starts here
  if (in.has("x_max")) {
    load_env_state(in, rng_, episode_, {{"position", &position_}, {"velocity", &velocity_}, {"x_max", &x_max_}});
  } else {
    load_env_state(in, rng_, episode_, {{"position", &position_}, {"velocity", &velocity_}});
    x_max_ = position_;
  }
}

void MountainCarContinuous::measure_episode(std::span<double> out) const {
  episode_.check_size("measure buffer", out.size(), 1);
  out[0] = x_max_;
}

void MountainCarContinuous::write_observation(std::span<float> observation) const {
  observation[0] = static_cast<float>(position_);
  observation[1] = static_cast<float>(velocity_);
}

}  // namespace xplore::classic
