// SPDX-License-Identifier: MIT
// Behaviour noise on a learner's greedy action, shared by explorers: Gaussian or
// uniform-with-probability-epsilon for Box actions, epsilon-greedy for Discrete ones,
// with a linear epsilon schedule (the parameters of epsilon_greedy-v1).
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include "xplore/archive.h"
#include "xplore/config_schema.h"
#include "xplore/learner.h"
#include "xplore/metrics.h"
#include "xplore/params.h"
#include "xplore/pimpl.h"
#include "xplore/rng.h"
#include "xplore/space.h"

namespace xplore {

// How a continuous action is perturbed.
enum class Noise {
  gaussian,  // greedy + N(0, sigma) * half the action range, clipped to the box
  uniform,   // with probability epsilon a uniform action in the box, else greedy
};

struct NoiseConfig {
  Noise noise = Noise::gaussian;
  double sigma = 0.1;
  double epsilon = 1.0;
  double epsilon_final = 0.01;
  std::uint64_t decay_start = 0;
  std::uint64_t decay_steps = 250000;
  std::uint64_t random_steps = 0;
};

// Greedy action plus noise: Gaussian or uniform-with-probability-epsilon for Box actions,
// epsilon-greedy for Discrete ones, epsilon decaying linearly over act() calls.
class ActionNoise {
 public:
  // The noise parameters (noise, sigma, epsilon, epsilon_final, decay_start, decay_steps,
  // random_steps), bound to NoiseConfig's fields: an explorer includes them in its own
  // schema. Reading refuses epsilon_final > epsilon.
  static const ConfigSchema<NoiseConfig>& config_schema();

  ActionNoise();
  XPLORE_PIMPL_MEMBERS(ActionNoise);
  // Noise over `learner`'s greedy actions in `action_space`, drawing from `rng`.
  ActionNoise(NoiseConfig config, const Space& action_space, Learner* learner, Rng rng);

  // Writes the behaviour action for an observation and advances the schedule.
  void act(std::span<const float> obs, std::span<float> action);

  // epsilon after `step` behaviour steps.
  double epsilon_at(std::uint64_t step) const;
  // Behaviour steps taken so far.
  std::uint64_t steps() const;
  // True when the epsilon schedule drives the noise (discrete, or continuous "uniform").
  bool uses_epsilon() const;
  // A name for the mode, stored in checkpoints so a mismatched load fails.
  std::string mode_name() const;

  // Adds epsilon (or sigma) and random_fraction, then resets the window behind the latter.
  void report(Metrics& out);
  // The share of behaviour steps since the last call (or report) that took a random
  // action; resets the window.
  double take_random_fraction();
  // Writes the counters and the stream under "name/".
  void save(ArchiveWriter& out, std::string_view name) const;
  // Restores them; throws ArchiveError when the checkpoint was written in another mode.
  void load(const ArchiveReader& in, std::string_view name);

 private:
  void random_action(std::span<float> action);

  struct Impl;  // the schedule, the stream and the counters (src/action_noise.cc)
  Pimpl<Impl> impl_;
};

}  // namespace xplore
