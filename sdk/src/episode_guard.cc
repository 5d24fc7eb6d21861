// SPDX-License-Identifier: MIT
// The episode protocol's bookkeeping (xplore/episode_guard.h).
#include "xplore/episode_guard.h"

#include <cmath>

namespace xplore {

EpisodeGuard::EpisodeGuard(std::string env_id) : env_id_(std::move(env_id)) {}

void EpisodeGuard::begin() {
  running_ = true;
  ever_started_ = true;
  steps_ = 0;
}

void EpisodeGuard::check_step(std::span<const float> action, std::size_t action_dim, std::span<const float> observation,
                              std::size_t observation_dim) const {
  if (!running_) {
    throw EnvUsageError(env_id_ + ": step() called " +
                        (ever_started_ ? "after the episode ended; call reset() first" : "before reset()"));
  }
  check_size("action", action.size(), action_dim);
  check_size("observation buffer", observation.size(), observation_dim);
}

void EpisodeGuard::check_finite(std::span<const float> action) const {
  for (std::size_t i = 0; i < action.size(); ++i)
    if (!std::isfinite(action[i])) throw EnvUsageError(env_id_ + ": action[" + std::to_string(i) + "] is not finite");
}

void EpisodeGuard::check_size(const char* what, std::size_t found, std::size_t expected) const {
  if (found != expected) {
    throw EnvUsageError(env_id_ + ": " + what + " has the wrong size; expected " + std::to_string(expected) +
                        " float(s), found " + std::to_string(found));
  }
}

void EpisodeGuard::check_running(const char* what) const {
  if (!running_) throw EnvUsageError(env_id_ + ": " + what + " needs a running episode");
}

bool EpisodeGuard::count_step(int max_episode_steps) {
  ++steps_;
  return steps_ >= max_episode_steps;
}

void EpisodeGuard::end_if(bool ended) {
  if (ended) running_ = false;
}

void EpisodeGuard::save(ArchiveWriter& out) const {
  ArchiveWriter w = out.scope("episode");
  w.put_string("env", env_id_);
  w.put_u64("running", running_ ? 1 : 0);
  w.put_u64("ever_started", ever_started_ ? 1 : 0);
  w.put_u64("steps", static_cast<std::uint64_t>(steps_));
}

void EpisodeGuard::load(const ArchiveReader& in) {
  const ArchiveReader r = in.scope("episode");
  const std::string saved_by = r.get_string("env");
  if (saved_by != env_id_) throw ArchiveError(env_id_ + ": cannot load an episode state saved by " + saved_by);
  running_ = r.get_u64("running") != 0;
  ever_started_ = r.get_u64("ever_started") != 0;
  steps_ = static_cast<int>(r.get_u64("steps"));
}

}  // namespace xplore
