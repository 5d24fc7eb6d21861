// SPDX-License-Identifier: MIT
// Behaviour noise of one actor: Gaussian or uniform for Box actions, epsilon for Discrete.
#pragma once

#include <cstdint>
#include <span>
#include <string_view>

#include "config.h"
#include "xplore/archive.h"
#include "xplore/rng.h"
#include "xplore/space.h"

namespace xplore::qxplore {

// One actor's noise with its own stream and step counter, so the two actors of QXplore
// never shift each other's draws.
class ActionNoise {
 public:
  ActionNoise() = default;
  ActionNoise(const NoiseConfig& config, const Space& action_space, Rng rng);

  // Starts one behaviour step: true when this step takes a random action (the epsilon
  // branch), in which case the caller need not ask its policy for a greedy action.
  bool begin_step();
  // Writes a uniformly random action (a random index for Discrete spaces).
  void random_action(std::span<float> action);
  // Perturbs a greedy action in place (Gaussian mode) and keeps it inside the space.
  void perturb(std::span<float> action);

  // The epsilon of the linear schedule after `step` behaviour steps.
  double epsilon_at(std::uint64_t step) const;
  // True when the epsilon schedule drives this noise (Discrete, or the "uniform" mode).
  bool uses_epsilon() const { return discrete_ || config_.kind == NoiseKind::uniform; }
  // Behaviour steps taken so far.
  std::uint64_t steps() const { return steps_; }
  // Share of the steps since the last call that took a random action; resets the count.
  double take_random_fraction();

  // Writes the counters and the stream under "name/".
  void save(ArchiveWriter& out, std::string_view name) const;
  // Restores what save() wrote.
  void load(const ArchiveReader& in, std::string_view name);

 private:
  NoiseConfig config_;
  Space space_;
  bool discrete_ = false;
  Rng rng_;
  std::uint64_t steps_ = 0;
  std::uint64_t window_steps_ = 0, window_random_ = 0;
};

}  // namespace xplore::qxplore
