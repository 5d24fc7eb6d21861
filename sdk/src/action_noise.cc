// SPDX-License-Identifier: MIT
// Behaviour noise over a learner's greedy action: Gaussian or uniform for Box actions,
// linearly decaying epsilon-greedy for Discrete ones.
#include "xplore/action_noise.h"

#include <algorithm>
#include <stdexcept>

namespace xplore {

void ActionNoise::add_to_schema(ParamSchema& s) {
  s.add_string("noise", "gaussian",
               "continuous actions: \"gaussian\" (greedy + N(0, sigma) x half range, clipped) or \"uniform\" "
               "(a uniform random action with probability epsilon); ignored for discrete actions")
      .one_of({"gaussian", "uniform"});
  s.add_real("sigma", 0.1, "Gaussian noise scale, as a fraction of half the action range (TD3's 0.1)").range(0.0, 10.0);
  s.add_real("epsilon", 1.0, "probability of a random action at the start of the schedule").range(0.0, 1.0);
  s.add_real("epsilon_final", 0.01, "probability of a random action once the decay is over (Dopamine's 0.01)")
      .range(0.0, 1.0);
  s.add_int("decay_start", 0, "behaviour steps before the decay begins; epsilon holds its start value until then")
      .at_least(0);
  s.add_int("decay_steps", 250000, "behaviour steps over which epsilon falls linearly to epsilon_final (0: at once)")
      .at_least(0);
  s.add_int("random_steps", 0, "first behaviour steps that take uniform random actions whatever the mode")
      .at_least(0);
}

NoiseConfig ActionNoise::config_from(const Params& p) {
  NoiseConfig c;
  const std::string& noise = p.get_string("noise");
  if (noise == "gaussian") c.noise = Noise::gaussian;
  else if (noise == "uniform") c.noise = Noise::uniform;
  else throw ParamError("noise", "unknown noise \"" + noise + "\"; expected gaussian or uniform");
  c.sigma = p.get_real("sigma");
  c.epsilon = p.get_real("epsilon");
  c.epsilon_final = p.get_real("epsilon_final");
  if (c.epsilon_final > c.epsilon)
    throw ParamError("epsilon_final", "epsilon_final (" + std::to_string(c.epsilon_final) +
                                          ") must not exceed epsilon (" + std::to_string(c.epsilon) +
                                          "); the schedule only decays");
  c.decay_start = static_cast<std::uint64_t>(p.get_int("decay_start"));
  c.decay_steps = static_cast<std::uint64_t>(p.get_int("decay_steps"));
  c.random_steps = static_cast<std::uint64_t>(p.get_int("random_steps"));
  return c;
}

ActionNoise::ActionNoise(NoiseConfig config, const Space& action_space, Learner* learner, Rng rng)
    : config_(config),
      action_space_(action_space),
      discrete_(action_space.is_discrete()),
      learner_(learner),
      rng_(rng) {
  if (learner_ == nullptr) throw std::invalid_argument("action noise: the context has no learner");
  if (config_.epsilon_final > config_.epsilon)
    throw ParamError("epsilon_final", "epsilon_final must not exceed epsilon; the schedule only decays");
  const std::string problem = action_space_.validate();
  if (!problem.empty()) throw std::invalid_argument("action noise: bad action space: " + problem);
}

double ActionNoise::epsilon_at(std::uint64_t step) const {
  if (step < config_.decay_start) return config_.epsilon;
  const std::uint64_t into = step - config_.decay_start;
  if (config_.decay_steps == 0 || into >= config_.decay_steps) return config_.epsilon_final;
  const double progress = static_cast<double>(into) / static_cast<double>(config_.decay_steps);
  return config_.epsilon + (config_.epsilon_final - config_.epsilon) * progress;
}

void ActionNoise::random_action(std::span<float> action) {
  if (discrete_) {
    action[0] = static_cast<float>(rng_.integer(action_space_.n()));
    return;
  }
  const auto& low = action_space_.low();
  const auto& high = action_space_.high();
  for (std::size_t i = 0; i < action.size(); ++i) action[i] = rng_.uniform(low[i], high[i]);
}

void ActionNoise::act(std::span<const float> obs, std::span<float> action) {
  if (action.size() != action_space_.dim())
    throw std::invalid_argument("action noise: action buffer has " + std::to_string(action.size()) +
                                " floats, expected " + std::to_string(action_space_.dim()));
  const std::uint64_t step = steps_++;
  ++window_steps_;

  // warm-up: purely random actions
  if (step < config_.random_steps) {
    random_action(action);
    ++window_random_;
    return;
  }

  // epsilon-greedy: discrete actions and continuous "uniform" noise
  const auto& low = action_space_.low();
  const auto& high = action_space_.high();
  if (uses_epsilon()) {
    if (rng_.uniform() < static_cast<float>(epsilon_at(step))) {
      random_action(action);
      ++window_random_;
      return;
    }
    learner_->act(obs, ActMode::greedy, action);
    if (!discrete_)
      for (std::size_t i = 0; i < action.size(); ++i) action[i] = std::clamp(action[i], low[i], high[i]);
    return;
  }

  // gaussian: perturb every greedy action, scaled to half the range of each dimension
  learner_->act(obs, ActMode::greedy, action);
  for (std::size_t i = 0; i < action.size(); ++i) {
    const float half_range = 0.5f * (high[i] - low[i]);
    const float noisy = action[i] + rng_.normal() * static_cast<float>(config_.sigma) * half_range;
    action[i] = std::clamp(noisy, low[i], high[i]);
  }
}

std::string ActionNoise::mode_name() const {
  if (discrete_) return "discrete";
  return config_.noise == Noise::gaussian ? "gaussian" : "uniform";
}

void ActionNoise::report(Metrics& out) {
  if (uses_epsilon()) out.add("epsilon", epsilon_at(steps_));
  else out.add("sigma", config_.sigma);
  out.add("random_fraction", take_random_fraction());
}

double ActionNoise::take_random_fraction() {
  const double f = window_steps_ ? static_cast<double>(window_random_) / static_cast<double>(window_steps_) : 0.0;
  window_steps_ = 0;
  window_random_ = 0;
  return f;
}

void ActionNoise::save(ArchiveWriter& out, std::string_view name) const {
  ArchiveWriter w = out.scope(name);
  w.put_string("mode", mode_name());
  w.put_u64("steps", steps_);
  w.put_u64("window_steps", window_steps_);
  w.put_u64("window_random", window_random_);
  w.put_rng("rng", rng_);
}

void ActionNoise::load(const ArchiveReader& in, std::string_view name) {
  const ArchiveReader r = in.scope(name);
  const std::string mode = r.get_string("mode");
  if (mode != mode_name())
    throw ArchiveError("checkpoint noise was written in mode \"" + mode + "\", this explorer runs \"" +
                       mode_name() + "\"");
  steps_ = r.get_u64("steps");
  window_steps_ = r.get_u64("window_steps");
  window_random_ = r.get_u64("window_random");
  r.get_rng("rng", rng_);
}

}  // namespace xplore
