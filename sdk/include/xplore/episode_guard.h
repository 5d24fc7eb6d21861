// SPDX-License-Identifier: MIT
// The episode protocol's bookkeeping for env authors: whether an episode runs, how many
// steps it has taken, and the checks every step needs, each failing with an EnvUsageError
// that names the env. Every first-party env holds one; so can yours.
#pragma once

#include <cstddef>
#include <span>
#include <string>

#include "xplore/archive.h"
#include "xplore/env.h"

namespace xplore {

class EpisodeGuard {
 public:
  // A guard for the env `env_id` (named in every error).
  explicit EpisodeGuard(std::string env_id);

  // Marks the start of an episode (reset).
  void begin();

  // Throws unless a step may run now: inside an episode (not before the first reset, not
  // after the end), with an action of `action_dim` floats and an observation buffer of
  // `observation_dim`.
  void check_step(std::span<const float> action, std::size_t action_dim, std::span<const float> observation,
                  std::size_t observation_dim) const;
  // Throws unless every action value is finite (for Box actions; a Discrete env checks its
  // action against the space instead).
  void check_finite(std::span<const float> action) const;
  // Throws unless a buffer called `what` holds `expected` floats.
  void check_size(const char* what, std::size_t found, std::size_t expected) const;
  // Throws unless an episode is running (for what only makes sense inside one, such as
  // setting the state), naming `what` was asked.
  void check_running(const char* what) const;

  // Counts one step; true when it reaches `max_episode_steps` (a truncation). The episode
  // goes on until end_if says it is over.
  bool count_step(int max_episode_steps);
  // Ends the episode when `ended` (terminated or truncated).
  void end_if(bool ended);

  // The guard's state by name under "episode/" (the env's id, running, ever started,
  // steps), for an env's save_state; load throws ArchiveError for a state another env saved.
  void save(ArchiveWriter& out) const;
  void load(const ArchiveReader& in);

  bool running() const { return running_; }
  int steps() const { return steps_; }
  const std::string& env_id() const { return env_id_; }

 private:
  std::string env_id_;
  bool running_ = false;
  bool ever_started_ = false;
  int steps_ = 0;
};

}  // namespace xplore
