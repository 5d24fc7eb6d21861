// SPDX-License-Identifier: MIT
// The episode protocol shared by the MuJoCo envs: step only inside an episode, action and
// observation buffers of the right size, finite actions, truncation at the limit.
#pragma once

#include <cmath>
#include <cstdint>
#include <span>
#include <string>

#include "xplore/archive.h"
#include "xplore/env.h"

namespace xplore::mujoco {

// Tracks whether an episode is running and how many steps it has taken; throws
// EnvUsageError when the Env protocol is broken.
class EpisodeGuard {
 public:
  // Creates a guard for the env `env_id` (named in error messages).
  explicit EpisodeGuard(std::string env_id) : env_id_(std::move(env_id)) {}

  // Marks the start of an episode.
  void begin() {
    running_ = true;
    ever_started_ = true;
    steps_ = 0;
  }

  // Throws unless a step is allowed now with these buffer sizes and a finite action.
  void check_step(std::span<const float> action, std::size_t action_dim, std::span<float> observation,
                  std::size_t observation_dim) const {
    if (!running_) {
      throw EnvUsageError(env_id_ + ": step() called " +
                          (ever_started_ ? "after the episode ended; call reset() first" : "before reset()"));
    }
    check_size("action", action.size(), action_dim);
    check_size("observation buffer", observation.size(), observation_dim);
    for (std::size_t i = 0; i < action.size(); ++i) {
      if (!std::isfinite(action[i])) throw EnvUsageError(env_id_ + ": action[" + std::to_string(i) + "] is not finite");
    }
  }

  // Throws unless a buffer called `what` holds `expected` floats.
  void check_size(const char* what, std::size_t found, std::size_t expected) const {
    if (found != expected) {
      throw EnvUsageError(env_id_ + ": " + what + " has the wrong size; expected " + std::to_string(expected) +
                          " float(s), found " + std::to_string(found));
    }
  }

  // Counts a step; true when this step reaches the limit (the episode is then over).
  bool count_step(int max_episode_steps) {
    ++steps_;
    const bool truncated = steps_ >= max_episode_steps;
    if (truncated) running_ = false;
    return truncated;
  }

  // Writes the env id and the guard's state (running, ever started, steps) for save_state.
  void save(ArchiveWriter& out) const {
    out.put_string("env", env_id_);
    const std::uint64_t v[3] = {running_, ever_started_, static_cast<std::uint64_t>(steps_)};
    out.put_u64s("episode", v);
  }

  // Restores what save wrote; throws ArchiveError when it was saved by another env.
  void load(const ArchiveReader& in) {
    const std::string saved_by = in.get_string("env");
    if (saved_by != env_id_) throw ArchiveError(env_id_ + ": cannot load a state saved by " + saved_by);
    std::uint64_t v[3];
    in.get_u64s("episode", v);
    running_ = v[0] != 0;
    ever_started_ = v[1] != 0;
    steps_ = static_cast<int>(v[2]);
  }

  bool running() const { return running_; }
  int steps() const { return steps_; }
  const std::string& env_id() const { return env_id_; }

 private:
  std::string env_id_;
  bool running_ = false;
  bool ever_started_ = false;
  int steps_ = 0;
};

}  // namespace xplore::mujoco
