// SPDX-License-Identifier: MIT
// Behaviour noise over a learner's greedy action: Gaussian or uniform for Box actions,
// linearly decaying epsilon-greedy for Discrete ones.
#include "xplore/action_noise.h"

#include <algorithm>
#include <stdexcept>

namespace xplore {

const ConfigSchema<NoiseConfig>& ActionNoise::config_schema() {
  static const ConfigSchema<NoiseConfig> schema = [] {
    ConfigSchema<NoiseConfig> s;
    s.add_choice("noise", &NoiseConfig::noise, {{"gaussian", Noise::gaussian}, {"uniform", Noise::uniform}},
                 "continuous actions: \"gaussian\" (greedy + N(0, sigma) x half range, clipped) or \"uniform\" "
                 "(a uniform random action with probability epsilon); ignored for discrete actions");
    s.add("sigma", &NoiseConfig::sigma, "Gaussian noise scale, as a fraction of half the action range (TD3's 0.1)")
        .range(0.0, 10.0);
    s.add("epsilon", &NoiseConfig::epsilon, "probability of a random action at the start of the schedule")
        .range(0.0, 1.0);
    s.add("epsilon_final", &NoiseConfig::epsilon_final,
          "probability of a random action once the decay is over (Dopamine's 0.01)")
        .range(0.0, 1.0);
    s.add("decay_start", &NoiseConfig::decay_start,
          "behaviour steps before the decay begins; epsilon holds its start value until then")
        .at_least(0);
    s.add("decay_steps", &NoiseConfig::decay_steps,
          "behaviour steps over which epsilon falls linearly to epsilon_final (0: at once)")
        .at_least(0);
    s.add("random_steps", &NoiseConfig::random_steps,
          "first behaviour steps that take uniform random actions whatever the mode")
        .at_least(0);
    s.check([](const NoiseConfig& c) {
      if (c.epsilon_final > c.epsilon)
        throw ParamError("epsilon_final", "epsilon_final (" + std::to_string(c.epsilon_final) +
                                              ") must not exceed epsilon (" + std::to_string(c.epsilon) +
                                              "); the schedule only decays");
    });
    return s;
  }();
  return schema;
}

struct ActionNoise::Impl {
  NoiseConfig config_;
  Space action_space_;
  bool discrete_ = false;
  Learner* learner_ = nullptr;
  Rng rng_;
  std::uint64_t steps_ = 0;
  std::uint64_t window_steps_ = 0, window_random_ = 0;  // since the last report
};

ActionNoise::ActionNoise() = default;
XPLORE_PIMPL_MEMBERS_DEFAULT(ActionNoise);

ActionNoise::ActionNoise(NoiseConfig config, const Space& action_space, Learner* learner, Rng rng)
    : impl_(std::in_place, Impl{config, action_space, action_space.is_discrete(), learner, rng}) {
  if (learner == nullptr) throw std::invalid_argument("action noise: the context has no learner");
  if (config.epsilon_final > config.epsilon)
    throw ParamError("epsilon_final", "epsilon_final must not exceed epsilon; the schedule only decays");
  const std::string problem = action_space.validate();
  if (!problem.empty()) throw std::invalid_argument("action noise: bad action space: " + problem);
}

std::uint64_t ActionNoise::steps() const { return impl_->steps_; }
bool ActionNoise::uses_epsilon() const { return impl_->discrete_ || impl_->config_.noise == Noise::uniform; }

double ActionNoise::epsilon_at(std::uint64_t step) const {
  const Impl& self = *impl_;
  if (step < self.config_.decay_start) return self.config_.epsilon;
  const std::uint64_t into = step - self.config_.decay_start;
  if (self.config_.decay_steps == 0 || into >= self.config_.decay_steps) return self.config_.epsilon_final;
  const double progress = static_cast<double>(into) / static_cast<double>(self.config_.decay_steps);
  return self.config_.epsilon + (self.config_.epsilon_final - self.config_.epsilon) * progress;
}

void ActionNoise::random_action(std::span<float> action) {
  Impl& self = *impl_;
  if (self.discrete_) {
    action[0] = static_cast<float>(self.rng_.integer(self.action_space_.n()));
    return;
  }
  const auto& low = self.action_space_.low();
  const auto& high = self.action_space_.high();
  for (std::size_t i = 0; i < action.size(); ++i) action[i] = self.rng_.uniform(low[i], high[i]);
}

void ActionNoise::act(std::span<const float> obs, std::span<float> action) {
  Impl& self = *impl_;
  if (action.size() != self.action_space_.dim())
    throw std::invalid_argument("action noise: action buffer has " + std::to_string(action.size()) +
                                " floats, expected " + std::to_string(self.action_space_.dim()));
  const std::uint64_t step = self.steps_++;
  ++self.window_steps_;

  // warm-up: purely random actions
  if (step < self.config_.random_steps) {
    random_action(action);
    ++self.window_random_;
    return;
  }

  // epsilon-greedy: discrete actions and continuous "uniform" noise
  const auto& low = self.action_space_.low();
  const auto& high = self.action_space_.high();
  if (uses_epsilon()) {
    if (self.rng_.uniform() < static_cast<float>(epsilon_at(step))) {
      random_action(action);
      ++self.window_random_;
      return;
    }
    self.learner_->act(obs, ActMode::greedy, action);
    if (!self.discrete_)
      for (std::size_t i = 0; i < action.size(); ++i) action[i] = std::clamp(action[i], low[i], high[i]);
    return;
  }

  // gaussian: perturb every greedy action, scaled to half the range of each dimension
  self.learner_->act(obs, ActMode::greedy, action);
  for (std::size_t i = 0; i < action.size(); ++i) {
    const float half_range = 0.5f * (high[i] - low[i]);
    const float noisy = action[i] + self.rng_.normal() * static_cast<float>(self.config_.sigma) * half_range;
    action[i] = std::clamp(noisy, low[i], high[i]);
  }
}

std::string ActionNoise::mode_name() const {
  if (impl_->discrete_) return "discrete";
  return impl_->config_.noise == Noise::gaussian ? "gaussian" : "uniform";
}

void ActionNoise::report(Metrics& out) {
  if (uses_epsilon()) out.add("epsilon", epsilon_at(impl_->steps_));
  else out.add("sigma", impl_->config_.sigma);
  out.add("random_fraction", take_random_fraction());
}

double ActionNoise::take_random_fraction() {
  Impl& self = *impl_;
  const double f = self.window_steps_ ? static_cast<double>(self.window_random_) / static_cast<double>(self.window_steps_) : 0.0;
  self.window_steps_ = 0;
  self.window_random_ = 0;
  return f;
}

void ActionNoise::save(ArchiveWriter& out, std::string_view name) const {
  const Impl& self = *impl_;
  ArchiveWriter w = out.scope(name);
  w.put_string("mode", mode_name());
  w.put_u64("steps", self.steps_);
  w.put_u64("window_steps", self.window_steps_);
  w.put_u64("window_random", self.window_random_);
  w.put_rng("rng", self.rng_);
}

void ActionNoise::load(const ArchiveReader& in, std::string_view name) {
  Impl& self = *impl_;
  const ArchiveReader r = in.scope(name);
  const std::string mode = r.get_string("mode");
  if (mode != mode_name())
    throw ArchiveError("checkpoint noise was written in mode \"" + mode + "\", this explorer runs \"" +
                       mode_name() + "\"");
  self.steps_ = r.get_u64("steps");
  self.window_steps_ = r.get_u64("window_steps");
  self.window_random_ = r.get_u64("window_random");
  r.get_rng("rng", self.rng_);
}

}  // namespace xplore
