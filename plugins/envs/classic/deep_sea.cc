// SPDX-License-Identifier: MIT
// classic/DeepSea-v0: bsuite's DeepSea (deterministic by default) with a seeded, fixed action mapping.
#include "deep_sea.h"

#include <algorithm>

namespace xplore::classic {

const ConfigSchema<DeepSea::Config>& DeepSea::config_schema() {
  static const ConfigSchema<Config> schema = [] {
    ConfigSchema<Config> s;
    s.add("size", &Config::size, "side N of the N x N grid; an episode lasts N steps").range(2, 64);
    s.add("mapping_seed", &Config::mapping_seed,
          "seed of the action mapping (fixed for the env's life, not changed by reset seeds)")
        .at_least(0);
    s.add_choice("action_mapping", &Config::mapping,
                 {{"column", Mapping::column}, {"cell", Mapping::cell}, {"fixed", Mapping::fixed}},
                 "how the meaning of the actions is randomised: per \"column\", per \"cell\" (bsuite), or "
                 "\"fixed\" (action 1 is right)");
    s.add("move_cost", &Config::move_cost, "unscaled cost of a move right; each one costs move_cost / size")
        .range(0.0, 1.0);
    s.add("deterministic", &Config::deterministic,
          "false gives bsuite's stochastic variant: a right move fails with probability 1/N and the two "
          "bottom corners add N(0, 1) reward noise");
    return s;
  }();
  return schema;
}

DeepSea::DeepSea(Config config) : config_(config) {
  if (config_.size < 1) throw ParamError("size", "DeepSea size must be at least 1, found " + std::to_string(config_.size));
  const int n = config_.size;
  spec_.observation = Space::box(static_cast<std::size_t>(n) * n, 0.0f, 1.0f);
  spec_.action = Space::discrete(2);
  spec_.max_episode_steps = n;
  // the deterministic task has a fixed start and fixed dynamics: seeds change nothing
  spec_.seed_sensitive = !config_.deterministic;

  // draw the mapping from its own stream, so env seeds and the mapping never interact
  const std::size_t entries = config_.mapping == Mapping::cell ? static_cast<std::size_t>(n) * n : n;
  right_.assign(entries, 1);
  if (config_.mapping != Mapping::fixed) {
    Rng mapping_rng = Rng(config_.mapping_seed).derive("classic/DeepSea-v0/action_mapping");
    for (auto& r : right_) r = static_cast<std::uint8_t>(mapping_rng.integer(2));
  }
}

int DeepSea::right_action(int row, int column) const {
  if (config_.mapping == Mapping::cell) return right_[static_cast<std::size_t>(row) * config_.size + column];
  return right_[column];
}

void DeepSea::reset(std::optional<std::uint64_t> seed, std::span<float> observation) {
  episode_.check_size("observation buffer", observation.size(), spec_.observation.dim());
  reseed(rng_, seed);
  row_ = 0;
  column_ = 0;
  reached_goal_ = false;
  episode_.begin();
  write_observation(observation);
}

StepResult DeepSea::step(std::span<const float> action, std::span<float> observation) {
  episode_.check_step(action, 1, observation, spec_.observation.dim());
  if (!spec_.action.contains(action)) {
    throw EnvUsageError(episode_.env_id() + ": action must be 0 or 1 (Discrete(2)), found " +
                        std::to_string(action[0]));
  }
  const int n = config_.size;
  const bool right = static_cast<int>(action[0]) == right_action(row_, column_);

  double reward = 0.0;
  // the treasure: moving right from the bottom-right cell (only reachable by N rights)
  if (right && column_ == n - 1) {
    reward += kGoalReward;
    reached_goal_ = true;
  }
  // stochastic variant: reward noise on the bottom row's two corners
  if (!config_.deterministic && row_ == n - 1 && (column_ == 0 || column_ == n - 1)) {
    reward += rng_.normal();
  }
  // every move right pays a small cost (even when the wind blocks it); left moves are free
  if (right) {
    const bool moves = config_.deterministic || rng_.uniform() > 1.0f / static_cast<float>(n);
    if (moves) column_ = std::min(column_ + 1, n - 1);
    reward -= config_.move_cost / n;
  } else {
    column_ = std::max(column_ - 1, 0);
  }
  ++row_;

  StepResult r;
  r.reward = static_cast<float>(reward);
  episode_.count_step(spec_.max_episode_steps);
  r.terminated = row_ >= n;
  r.truncated = false;
  r.is_success = reached_goal_ ? 1.0f : 0.0f;
  episode_.end_if(r.terminated);
  write_observation(observation);
  return r;
}

void DeepSea::write_observation(std::span<float> observation) const {
  // one-hot of the agent's cell, row-major; all zeros once past the bottom row (bsuite)
  std::fill(observation.begin(), observation.end(), 0.0f);
  if (row_ < config_.size) observation[static_cast<std::size_t>(row_) * config_.size + column_] = 1.0f;
}

}  // namespace xplore::classic
