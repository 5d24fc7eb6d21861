// SPDX-License-Identifier: MIT
// A learner's own value estimates beside the returns that followed: Q(s, a) of the actions
// played, Q of its own greedy action at the same states, and the discounted return from
// each step, along played episodes (`xplore render --values`). Whether Q over- or
// under-estimates where its policy goes, or values another policy's states without
// choosing the actions that lead there, is read off these columns.
#pragma once

#include <cstddef>
#include <cstdio>
#include <filesystem>
#include <span>
#include <vector>

#include "xplore/learner.h"

namespace xplore::kernel {

// The steps of played episodes, in order: each step's observation, action and reward.
class PlayedSteps {
 public:
  PlayedSteps(std::size_t obs_dim, std::size_t act_dim) : obs_dim_(obs_dim), act_dim_(act_dim) {}
  void add(int episode, std::span<const float> obs, std::span<const float> action, float reward);
  std::size_t size() const { return episode_.size(); }

  // Q(s, a) of each step's action, as the learner's signed TD error gives it at a terminal
  // transition of zero reward (learner.h: delta = Q(s, a) - r there), in one call
  std::vector<float> values_of_actions(Learner& learner) const;
  // Q(s, pi(s)) of the learner's own greedy action at each step's state
  std::vector<float> values_of_greedy_actions(Learner& learner) const;
  // each step's discounted return to the end of its episode (cut where the episode was)
  std::vector<double> returns_to_go(double gamma) const;

  int episode(std::size_t i) const { return episode_[i]; }
  int step(std::size_t i) const { return step_[i]; }
  float reward(std::size_t i) const { return reward_[i]; }

 private:
  std::vector<float> values(Learner& learner, const std::vector<float>& actions) const;
  std::size_t obs_dim_, act_dim_;
  std::vector<int> episode_, step_;
  std::vector<float> obs_, action_, reward_;
};

// The values CSV: opened (as FILE.partial, its folders made) before anything is played,
// so a path that cannot be written fails at once, and renamed to FILE only when written
// whole; a render that fails on the way leaves nothing behind.
class ValuesCsv {
 public:
  explicit ValuesCsv(std::filesystem::path file);
  ~ValuesCsv();
  ValuesCsv(const ValuesCsv&) = delete;
  ValuesCsv& operator=(const ValuesCsv&) = delete;

  // episode,step,reward,return_to_go,q_played,q_greedy, a row a step; then FILE is there
  void write(const PlayedSteps& steps, std::span<const double> returns, std::span<const float> q_played,
             std::span<const float> q_greedy);

 private:
  std::filesystem::path file_, partial_;
  std::FILE* out_ = nullptr;
};

}  // namespace xplore::kernel
