// epsilon_greedy-v1: one actor that perturbs the learner's greedy action.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "xplore/explorer.h"
#include "xplore/params.h"
#include "xplore/rng.h"

namespace xplore::epsilon_greedy {

// How a continuous action is perturbed.
enum class Noise {
  gaussian,  // greedy + N(0, sigma) * half the action range, clipped to the box
  uniform,   // with probability epsilon a uniform action in the box, else greedy
};

class EpsilonGreedy : public Explorer {
 public:
  struct Config {
    Noise noise = Noise::gaussian;
    double sigma = 0.1;
    double epsilon = 1.0;
    double epsilon_final = 0.01;
    std::uint64_t decay_start = 0;
    std::uint64_t decay_steps = 250000;
    std::uint64_t random_steps = 0;
  };

  // The parameters a manifest may set for this explorer.
  static ParamSchema schema();
  // Reads a Config from parameters already validated against schema(); throws ParamError
  // for combinations the schema cannot express (epsilon_final above epsilon).
  static Config config_from(const Params& p);

  // Builds the explorer over the context's learner and action space.
  EpsilonGreedy(Config config, const ExplorerContext& context);

  int num_actors() const override { return 1; }
  void act(int actor, std::span<const float> obs, std::span<float> action) override;
  void make_batch(std::span<ReplayBuffer* const> streams, Batch& batch) override;
  void report(Metrics& out) override;
  void save(ArchiveWriter& out) const override;
  void load(const ArchiveReader& in) override;

  // The linear schedule: epsilon after `step` behaviour steps.
  double epsilon_at(std::uint64_t step) const;
  // The epsilon the next act() will use.
  double current_epsilon() const { return epsilon_at(steps_); }
  // Behaviour steps taken so far (act() calls).
  std::uint64_t steps() const { return steps_; }
  // True when the schedule drives this explorer (discrete actions, or continuous "uniform").
  bool uses_epsilon() const { return discrete_ || config_.noise == Noise::uniform; }

 private:
  void random_action(std::span<float> action);

  Config config_;
  Space action_space_;
  bool discrete_ = false;
  Learner* learner_ = nullptr;
  Rng act_rng_;     // noise and random actions
  Rng sample_rng_;  // minibatch sampling, independent of how often act() runs
  std::uint64_t steps_ = 0;
  // counts since the last report, for the random-action fraction
  std::uint64_t window_steps_ = 0;
  std::uint64_t window_random_ = 0;
};

}  // namespace xplore::epsilon_greedy
