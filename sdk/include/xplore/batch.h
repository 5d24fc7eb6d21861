// SPDX-License-Identifier: MIT
// A minibatch of transitions in row-major float buffers owned by the SDK.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

namespace xplore {

// Rows of (obs, action, reward, next_obs, terminated). Sized once, reused every step.
class Batch {
 public:
  Batch() = default;
  Batch(std::size_t size, std::size_t obs_dim, std::size_t act_dim) { resize(size, obs_dim, act_dim); }
  void resize(std::size_t size, std::size_t obs_dim, std::size_t act_dim);

  std::size_t size() const { return size_; }
  std::size_t obs_dim() const { return obs_dim_; }
  std::size_t act_dim() const { return act_dim_; }

  std::span<float> obs(std::size_t i) { return {obs_.data() + i * obs_dim_, obs_dim_}; }
  std::span<float> action(std::size_t i) { return {action_.data() + i * act_dim_, act_dim_}; }
  std::span<float> next_obs(std::size_t i) { return {next_obs_.data() + i * obs_dim_, obs_dim_}; }
  std::span<const float> obs(std::size_t i) const { return {obs_.data() + i * obs_dim_, obs_dim_}; }
  std::span<const float> action(std::size_t i) const { return {action_.data() + i * act_dim_, act_dim_}; }
  std::span<const float> next_obs(std::size_t i) const { return {next_obs_.data() + i * obs_dim_, obs_dim_}; }

  // Whole columns, size() rows each.
  float* obs_data() { return obs_.data(); }
  float* action_data() { return action_.data(); }
  float* next_obs_data() { return next_obs_.data(); }
  const float* obs_data() const { return obs_.data(); }
  const float* action_data() const { return action_.data(); }
  const float* next_obs_data() const { return next_obs_.data(); }
  std::span<float> reward() { return reward_; }
  std::span<const float> reward() const { return reward_; }
  // 1 where the episode truly ended at this transition (no bootstrap), else 0.
  std::span<float> terminated() { return terminated_; }
  std::span<const float> terminated() const { return terminated_; }

 private:
  std::size_t size_ = 0, obs_dim_ = 0, act_dim_ = 0;
  std::vector<float> obs_, action_, reward_, next_obs_, terminated_;
};

}  // namespace xplore
