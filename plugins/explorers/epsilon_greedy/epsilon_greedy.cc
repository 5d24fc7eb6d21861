// epsilon_greedy-v1: Gaussian or uniform action noise for continuous actions, linearly
// decaying epsilon-greedy for discrete ones; uniform minibatches from the single stream.
#include "epsilon_greedy.h"

#include <algorithm>
#include <stdexcept>

namespace xplore::epsilon_greedy {

ParamSchema EpsilonGreedy::schema() {
  ParamSchema s;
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
  s.add_int("random_steps", 0, "first behaviour steps that take uniform random actions whatever the mode (TD3's start steps)")
      .at_least(0);
  return s;
}

EpsilonGreedy::Config EpsilonGreedy::config_from(const Params& p) {
  Config c;
  const std::string& noise = p.get_string("noise");
  if (noise == "gaussian") c.noise = Noise::gaussian;
  else if (noise == "uniform") c.noise = Noise::uniform;
  else throw ParamError("noise", "unknown noise \"" + noise + "\"; expected gaussian or uniform");
  c.sigma = p.get_real("sigma");
  c.epsilon = p.get_real("epsilon");
  c.epsilon_final = p.get_real("epsilon_final");
  if (c.epsilon_final > c.epsilon) {
    throw ParamError("epsilon_final", "epsilon_final (" + std::to_string(c.epsilon_final) +
                                          ") must not exceed epsilon (" + std::to_string(c.epsilon) +
                                          "); the schedule only decays");
  }
  c.decay_start = static_cast<std::uint64_t>(p.get_int("decay_start"));
  c.decay_steps = static_cast<std::uint64_t>(p.get_int("decay_steps"));
  c.random_steps = static_cast<std::uint64_t>(p.get_int("random_steps"));
  return c;
}

EpsilonGreedy::EpsilonGreedy(Config config, const ExplorerContext& context)
    : config_(config),
      action_space_(context.spec.action),
      discrete_(context.spec.action.is_discrete()),
      learner_(context.learner),
      act_rng_(context.rng.derive("act")),
      sample_rng_(context.rng.derive("sample")) {
  if (learner_ == nullptr) throw std::invalid_argument("epsilon_greedy-v1: the context has no learner");
  if (config_.epsilon_final > config_.epsilon) {
    throw ParamError("epsilon_final", "epsilon_final must not exceed epsilon; the schedule only decays");
  }
  const std::string problem = action_space_.validate();
  if (!problem.empty()) throw std::invalid_argument("epsilon_greedy-v1: bad action space: " + problem);
}

double EpsilonGreedy::epsilon_at(std::uint64_t step) const {
  if (step < config_.decay_start) return config_.epsilon;
  const std::uint64_t into = step - config_.decay_start;
  if (config_.decay_steps == 0 || into >= config_.decay_steps) return config_.epsilon_final;
  const double progress = static_cast<double>(into) / static_cast<double>(config_.decay_steps);
  return config_.epsilon + (config_.epsilon_final - config_.epsilon) * progress;
}

void EpsilonGreedy::random_action(std::span<float> action) {
  if (discrete_) {
    action[0] = static_cast<float>(act_rng_.integer(action_space_.n()));
    return;
  }
  const auto& low = action_space_.low();
  const auto& high = action_space_.high();
  for (std::size_t i = 0; i < action.size(); ++i) action[i] = act_rng_.uniform(low[i], high[i]);
}

void EpsilonGreedy::act(int actor, std::span<const float> obs, std::span<float> action) {
  if (actor != 0) throw std::out_of_range("epsilon_greedy-v1 has one actor (0), asked for actor " + std::to_string(actor));
  if (action.size() != action_space_.dim()) {
    throw std::invalid_argument("epsilon_greedy-v1: action buffer has " + std::to_string(action.size()) +
                                " floats, expected " + std::to_string(action_space_.dim()));
  }
  const std::uint64_t step = steps_++;
  ++window_steps_;

  // warm-up: purely random actions
  if (step < config_.random_steps) {
    random_action(action);
    ++window_random_;
    return;
  }

  // epsilon-greedy: discrete actions and continuous "uniform" noise
  if (uses_epsilon()) {
    if (act_rng_.uniform() < static_cast<float>(epsilon_at(step))) {
      random_action(action);
      ++window_random_;
      return;
    }
    learner_->act(obs, ActMode::greedy, action);
    // keep a continuous greedy action inside the box, as the gaussian mode does
    if (!discrete_) {
      for (std::size_t i = 0; i < action.size(); ++i)
        action[i] = std::clamp(action[i], action_space_.low()[i], action_space_.high()[i]);
    }
    return;
  }

  // gaussian: perturb every greedy action, scaled to half the range of each dimension
  learner_->act(obs, ActMode::greedy, action);
  const auto& low = action_space_.low();
  const auto& high = action_space_.high();
  for (std::size_t i = 0; i < action.size(); ++i) {
    const float half_range = 0.5f * (high[i] - low[i]);
    const float noisy = action[i] + act_rng_.normal() * static_cast<float>(config_.sigma) * half_range;
    action[i] = std::clamp(noisy, low[i], high[i]);
  }
}

void EpsilonGreedy::make_batch(std::span<ReplayBuffer* const> streams, Batch& batch) {
  if (streams.empty() || streams[0] == nullptr) throw std::invalid_argument("epsilon_greedy-v1: no replay stream");
  sample_uniform(*streams[0], sample_rng_, batch);
}

void EpsilonGreedy::report(Metrics& out) {
  if (uses_epsilon()) out.add("epsilon", current_epsilon());
  else out.add("sigma", config_.sigma);
  out.add("random_fraction",
          window_steps_ ? static_cast<double>(window_random_) / static_cast<double>(window_steps_) : 0.0);
  window_steps_ = 0;
  window_random_ = 0;
}

namespace {
// What kind of explorer wrote a checkpoint, so a mismatched load fails loudly.
std::string mode_name(bool discrete, Noise noise) {
  if (discrete) return "discrete";
  return noise == Noise::gaussian ? "gaussian" : "uniform";
}
}  // namespace

void EpsilonGreedy::save(ArchiveWriter& out) const {
  out.put_string("mode", mode_name(discrete_, config_.noise));
  out.put_u64("steps", steps_);
  out.put_u64("window_steps", window_steps_);
  out.put_u64("window_random", window_random_);
  out.put_rng("act_rng", act_rng_);
  out.put_rng("sample_rng", sample_rng_);
}

void EpsilonGreedy::load(const ArchiveReader& in) {
  const std::string mode = in.get_string("mode");
  if (mode != mode_name(discrete_, config_.noise)) {
    throw ArchiveError("epsilon_greedy-v1: checkpoint was written in mode \"" + mode + "\", this explorer runs \"" +
                       mode_name(discrete_, config_.noise) + "\"");
  }
  steps_ = in.get_u64("steps");
  window_steps_ = in.get_u64("window_steps");
  window_random_ = in.get_u64("window_random");
  in.get_rng("act_rng", act_rng_);
  in.get_rng("sample_rng", sample_rng_);
}

}  // namespace xplore::epsilon_greedy
