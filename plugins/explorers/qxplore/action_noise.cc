// SPDX-License-Identifier: MIT
// Behaviour noise of one actor: the epsilon schedule, Gaussian perturbation and clipping.
#include "action_noise.h"

#include <algorithm>
#include <string>

namespace xplore::qxplore {

ActionNoise::ActionNoise(const NoiseConfig& config, const Space& action_space, Rng rng)
    : config_(config), space_(action_space), discrete_(action_space.is_discrete()), rng_(rng) {}

double ActionNoise::epsilon_at(std::uint64_t step) const {
  if (step < config_.decay_start) return config_.epsilon;
  const std::uint64_t into = step - config_.decay_start;
  if (config_.decay_steps == 0 || into >= config_.decay_steps) return config_.epsilon_final;
  const double progress = static_cast<double>(into) / static_cast<double>(config_.decay_steps);
  return config_.epsilon + (config_.epsilon_final - config_.epsilon) * progress;
}

bool ActionNoise::begin_step() {
  const std::uint64_t step = steps_++;
  ++window_steps_;
  if (!uses_epsilon()) return false;
  const bool random = rng_.uniform() < static_cast<float>(epsilon_at(step));
  window_random_ += random ? 1 : 0;
  return random;
}

void ActionNoise::random_action(std::span<float> action) {
  if (discrete_) {
    action[0] = static_cast<float>(rng_.integer(space_.n()));
    return;
  }
  for (std::size_t i = 0; i < action.size(); ++i) action[i] = rng_.uniform(space_.low()[i], space_.high()[i]);
}

void ActionNoise::perturb(std::span<float> action) {
  if (discrete_) return;
  const auto& low = space_.low();
  const auto& high = space_.high();
  const bool gaussian = config_.kind == NoiseKind::gaussian;
  for (std::size_t i = 0; i < action.size(); ++i) {
    float a = action[i];
    if (gaussian) a += rng_.normal() * static_cast<float>(config_.sigma) * 0.5f * (high[i] - low[i]);
    action[i] = std::clamp(a, low[i], high[i]);
  }
}

double ActionNoise::take_random_fraction() {
  const double f = window_steps_ ? static_cast<double>(window_random_) / static_cast<double>(window_steps_) : 0.0;
  window_steps_ = 0;
  window_random_ = 0;
  return f;
}

void ActionNoise::save(ArchiveWriter& out, std::string_view name) const {
  const std::string n(name);
  const std::uint64_t counters[3] = {steps_, window_steps_, window_random_};
  out.put_u64s(n + "/counters", counters);
  out.put_rng(n + "/rng", rng_);
}

void ActionNoise::load(const ArchiveReader& in, std::string_view name) {
  const std::string n(name);
  std::uint64_t counters[3];
  in.get_u64s(n + "/counters", counters);
  steps_ = counters[0];
  window_steps_ = counters[1];
  window_random_ = counters[2];
  in.get_rng(n + "/rng", rng_);
}

}  // namespace xplore::qxplore
