// SPDX-License-Identifier: MIT
// epsilon_greedy-v1: one actor that perturbs the learner's greedy action.
#pragma once

#include <cstdint>
#include <span>

#include "xplore/action_noise.h"
#include "xplore/explorer.h"
#include "xplore/params.h"
#include "xplore/rng.h"

namespace xplore::epsilon_greedy {

using xplore::Noise;

class EpsilonGreedy : public Explorer {
 public:
  using Config = NoiseConfig;

  // The parameters a manifest may set for this explorer: the SDK's noise parameters.
  static ParamSchema schema() { return ActionNoise::config_schema().schema(); }
  // Reads a Config from parameters already validated against schema(); throws ParamError
  // for combinations the schema cannot express (epsilon_final above epsilon).
  static Config config_from(const Params& p) { return ActionNoise::config_schema().read(p); }

  // Builds the explorer over the context's learner and action space.
  EpsilonGreedy(Config config, const ExplorerContext& context);

  int num_actors() const override { return 1; }
  void act(int actor, std::span<const float> obs, std::span<float> action) override;
  void make_batch(std::span<ReplayBuffer* const> streams, Batch& batch) override;
  void report(Metrics& out) override { noise_.report(out); }
  void save(ArchiveWriter& out) const override;
  void load(const ArchiveReader& in) override;

  // The linear schedule: epsilon after `step` behaviour steps.
  double epsilon_at(std::uint64_t step) const { return noise_.epsilon_at(step); }
  // The epsilon the next act() will use.
  double current_epsilon() const { return noise_.epsilon_at(noise_.steps()); }
  // Behaviour steps taken so far (act() calls).
  std::uint64_t steps() const { return noise_.steps(); }
  // True when the schedule drives this explorer (discrete actions, or continuous "uniform").
  bool uses_epsilon() const { return noise_.uses_epsilon(); }

 private:
  ActionNoise noise_;  // noise and random actions
  Rng sample_rng_;     // minibatch sampling, independent of how often act() runs
};

}  // namespace xplore::epsilon_greedy
