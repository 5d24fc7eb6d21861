// SPDX-License-Identifier: MIT
// Shared pieces of the classic envs: the episode protocol guard and seeding helpers.
#pragma once

#include <cmath>
#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "xplore/archive.h"
#include "xplore/env.h"
#include "xplore/rng.h"

namespace xplore::classic {

// Tracks whether an episode is running and how many steps it has taken, and enforces
// the Env protocol (no step before reset or after the end, action of the right size).
class EpisodeGuard {
 public:
  // Creates a guard for an env called `env_name` (used in error messages).
  explicit EpisodeGuard(std::string env_name) : env_name_(std::move(env_name)) {}

  // Marks the start of a new episode.
  void begin() {
    running_ = true;
    ever_started_ = true;
    steps_ = 0;
  }

  // Checks that a step is allowed and the action has `expected` floats; throws EnvUsageError otherwise.
  void check_step(std::span<const float> action, std::size_t expected) const {
    if (!running_) {
      throw EnvUsageError(env_name_ + ": step() called " +
                          (ever_started_ ? std::string("after the episode ended; call reset() first")
                                         : std::string("before reset()")));
    }
    if (action.size() != expected) {
      throw EnvUsageError(env_name_ + ": action has the wrong size; expected " + std::to_string(expected) +
                          " float(s), found " + std::to_string(action.size()));
    }
  }

  // Counts one step; returns true when the time limit is reached at this step.
  bool count_step(int max_episode_steps) {
    ++steps_;
    return steps_ >= max_episode_steps;
  }

  // Marks the episode as ended when it terminated or was truncated.
  void finish_if(bool ended) {
    if (ended) running_ = false;
  }

  // The guard's state, for an env's save_state / load_state.
  void save(ArchiveWriter& out) const {
    const std::uint64_t v[3] = {running_, ever_started_, static_cast<std::uint64_t>(steps_)};
    out.put_u64s("episode", v);
  }
  void load(const ArchiveReader& in) {
    std::uint64_t v[3];
    in.get_u64s("episode", v);
    running_ = v[0] != 0;
    ever_started_ = v[1] != 0;
    steps_ = static_cast<int>(v[2]);
  }

  bool running() const { return running_; }
  int steps() const { return steps_; }
  const std::string& env_name() const { return env_name_; }

 private:
  std::string env_name_;
  bool running_ = false;
  bool ever_started_ = false;
  int steps_ = 0;
};

// An env's whole mid-episode state: its stream, its episode guard and its physical state.
inline void save_env_state(ArchiveWriter& out, const Rng& rng, const EpisodeGuard& episode,
                           std::span<const double> state) {
  out.put_rng("rng", rng);
  episode.save(out);
  out.put_doubles("state", state);
}

// Restores what save_env_state wrote; `state` must have the size that was saved.
inline void load_env_state(const ArchiveReader& in, Rng& rng, EpisodeGuard& episode, std::span<double> state) {
  in.get_rng("rng", rng);
  episode.load(in);
  in.get_doubles("state", state);
}

// Applies Gymnasium's seeding rule: an explicit seed restarts the stream, none continues it.
inline void reseed(Rng& rng, std::optional<std::uint64_t> seed) {
  if (seed) rng = Rng(*seed);
}

// Uniform double in [low, high) from 53 random bits (the envs keep their state in double).
inline double uniform_double(Rng& rng, double low, double high) {
  const double u = static_cast<double>(rng.next_u64() >> 11) * 0x1.0p-53;
  return low + (high - low) * u;
}

// Throws EnvUsageError unless every action value is finite.
inline void check_finite(std::span<const float> action, const std::string& env_name) {
  for (std::size_t i = 0; i < action.size(); ++i) {
    if (!std::isfinite(action[i])) {
      throw EnvUsageError(env_name + ": action[" + std::to_string(i) + "] is not finite");
    }
  }
}

// Throws EnvUsageError unless `observation` has room for exactly `expected` floats.
inline void check_observation_size(std::span<float> observation, std::size_t expected, const std::string& env_name) {
  if (observation.size() != expected) {
    throw EnvUsageError(env_name + ": observation buffer has the wrong size; expected " + std::to_string(expected) +
                        " float(s), found " + std::to_string(observation.size()));
  }
}

}  // namespace xplore::classic
