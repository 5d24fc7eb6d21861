// classic/MountainCarContinuous-v0: Gym's car-on-a-hill dynamics, goal bonus and action cost.
#include "mountain_car_continuous.h"

#include <algorithm>
#include <cmath>

namespace xplore::classic {

ParamSchema MountainCarContinuous::schema() {
  ParamSchema s;
  s.add_real("goal_velocity", 0.0, "the car must reach the goal at least this fast (Gym's default 0)")
      .range(0.0, kMaxSpeed);
  s.add_int("max_episode_steps", 999, "steps after which the episode is truncated").at_least(1);
  return s;
}

MountainCarContinuous::Config MountainCarContinuous::config_from(const Params& p) {
  Config c;
  c.goal_velocity = p.get_real("goal_velocity");
  c.max_episode_steps = static_cast<int>(p.get_int("max_episode_steps"));
  return c;
}

MountainCarContinuous::MountainCarContinuous(Config config) : config_(config) {
  spec_.observation = Space::box({static_cast<float>(kMinPosition), -static_cast<float>(kMaxSpeed)},
                                 {static_cast<float>(kMaxPosition), static_cast<float>(kMaxSpeed)});
  spec_.action = Space::box(1, -1.0f, 1.0f);
  spec_.max_episode_steps = config_.max_episode_steps;
}

void MountainCarContinuous::reset(std::optional<std::uint64_t> seed, std::span<float> observation) {
  check_observation_size(observation, 2, episode_.env_name());
  reseed(rng_, seed);
  // start: position ~ U(-0.6, -0.4), at rest
  position_ = uniform_double(rng_, -0.6, -0.4);
  velocity_ = 0.0;
  episode_.begin();
  write_observation(observation);
}

StepResult MountainCarContinuous::step(std::span<const float> action, std::span<float> observation) {
  episode_.check_step(action, 1);
  check_finite(action, episode_.env_name());
  check_observation_size(observation, 2, episode_.env_name());

  const double raw_action = static_cast<double>(action[0]);
  const double force = std::clamp(raw_action, -1.0, 1.0);

  // velocity from the engine and the slope, clipped; then position, clipped to the track
  velocity_ += force * kPower - 0.0025 * std::cos(3.0 * position_);
  velocity_ = std::clamp(velocity_, -kMaxSpeed, kMaxSpeed);
  position_ += velocity_;
  position_ = std::clamp(position_, kMinPosition, kMaxPosition);
  // the left wall is inelastic
  if (position_ == kMinPosition && velocity_ < 0.0) velocity_ = 0.0;

  StepResult r;
  r.terminated = position_ >= kGoalPosition && velocity_ >= config_.goal_velocity;
  // Gym charges the action as given, before clipping
  double reward = r.terminated ? kGoalReward : 0.0;
  reward -= 0.1 * raw_action * raw_action;
  r.reward = static_cast<float>(reward);
  r.truncated = episode_.count_step(config_.max_episode_steps);
  r.is_success = r.terminated ? 1.0f : 0.0f;
  episode_.finish_if(r.terminated || r.truncated);
  write_observation(observation);
  return r;
}

void MountainCarContinuous::set_state(double position, double velocity) {
  if (!episode_.running()) throw EnvUsageError(episode_.env_name() + ": set_state() needs a running episode");
  position_ = std::clamp(position, kMinPosition, kMaxPosition);
  velocity_ = std::clamp(velocity, -kMaxSpeed, kMaxSpeed);
}

void MountainCarContinuous::write_observation(std::span<float> observation) const {
  observation[0] = static_cast<float>(position_);
  observation[1] = static_cast<float>(velocity_);
}

}  // namespace xplore::classic
