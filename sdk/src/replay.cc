// SPDX-License-Identifier: MIT
// Replay streams: a preallocated ring of transitions with uniform sampling.
#include "xplore/replay.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>

namespace xplore {

ReplayBuffer::ReplayBuffer(std::size_t capacity, std::size_t obs_dim, std::size_t act_dim)
    : capacity_(capacity), obs_dim_(obs_dim), act_dim_(act_dim) {
  if (capacity == 0) throw std::invalid_argument("ReplayBuffer: capacity must be positive");
  obs_.resize(capacity * obs_dim);
  next_obs_.resize(capacity * obs_dim);
  action_.resize(capacity * act_dim);
  reward_.resize(capacity);
  terminated_.resize(capacity);
}

std::size_t ReplayBuffer::bytes_for(std::size_t capacity, std::size_t obs_dim, std::size_t act_dim) {
  return capacity * (2 * obs_dim + act_dim + 2) * sizeof(float);
}

void ReplayBuffer::add(std::span<const float> obs, std::span<const float> action, float reward,
                       std::span<const float> next_obs, bool terminated) {
  if (obs.size() != obs_dim_ || next_obs.size() != obs_dim_ || action.size() != act_dim_)
    throw std::invalid_argument("ReplayBuffer::add: expected obs " + std::to_string(obs_dim_) + " and action " +
                                std::to_string(act_dim_) + " floats, found " + std::to_string(obs.size()) + " and " +
                                std::to_string(action.size()));
  std::copy(obs.begin(), obs.end(), obs_.begin() + next_ * obs_dim_);
  std::copy(next_obs.begin(), next_obs.end(), next_obs_.begin() + next_ * obs_dim_);
  std::copy(action.begin(), action.end(), action_.begin() + next_ * act_dim_);
  reward_[next_] = reward;
  terminated_[next_] = terminated ? 1.0f : 0.0f;
  next_ = (next_ + 1) % capacity_;
  size_ = std::min(size_ + 1, capacity_);
  ++total_;
}

void ReplayBuffer::sample(Rng& rng, std::size_t first, std::size_t count, Batch& batch) const {
  if (size_ == 0) throw std::logic_error("ReplayBuffer::sample: the stream is empty");
  if (batch.obs_dim() != obs_dim_ || batch.act_dim() != act_dim_ || first + count > batch.size())
    throw std::invalid_argument("ReplayBuffer::sample: batch shape does not match the stream");
  for (std::size_t r = first; r < first + count; ++r) {
    const auto i = static_cast<std::size_t>(rng.integer(static_cast<std::int64_t>(size_)));
    std::memcpy(batch.obs(r).data(), obs_.data() + i * obs_dim_, obs_dim_ * sizeof(float));
    std::memcpy(batch.next_obs(r).data(), next_obs_.data() + i * obs_dim_, obs_dim_ * sizeof(float));
    std::memcpy(batch.action(r).data(), action_.data() + i * act_dim_, act_dim_ * sizeof(float));
    batch.reward()[r] = reward_[i];
    batch.terminated()[r] = terminated_[i];
  }
}

void ReplayBuffer::save(ArchiveWriter& out) const {
  const std::uint64_t shape[6] = {capacity_, obs_dim_, act_dim_, size_, next_, total_};
  out.put_u64s("shape", shape);
  // only the filled part is written
  out.put_floats("obs", std::span<const float>(obs_).first(size_ * obs_dim_));
  out.put_floats("next_obs", std::span<const float>(next_obs_).first(size_ * obs_dim_));
  out.put_floats("action", std::span<const float>(action_).first(size_ * act_dim_));
  out.put_floats("reward", std::span<const float>(reward_).first(size_));
  out.put_floats("terminated", std::span<const float>(terminated_).first(size_));
}

void ReplayBuffer::load(const ArchiveReader& in) {
  std::uint64_t shape[6];
  in.get_u64s("shape", shape);
  if (shape[0] != capacity_ || shape[1] != obs_dim_ || shape[2] != act_dim_)
    throw ArchiveError("replay stream in the checkpoint has capacity " + std::to_string(shape[0]) + ", obs " +
                       std::to_string(shape[1]) + ", action " + std::to_string(shape[2]) + "; this run expects " +
                       std::to_string(capacity_) + ", " + std::to_string(obs_dim_) + ", " + std::to_string(act_dim_));
  size_ = shape[3];
  next_ = shape[4];
  total_ = shape[5];
  in.get_floats("obs", std::span<float>(obs_).first(size_ * obs_dim_));
  in.get_floats("next_obs", std::span<float>(next_obs_).first(size_ * obs_dim_));
  in.get_floats("action", std::span<float>(action_).first(size_ * act_dim_));
  in.get_floats("reward", std::span<float>(reward_).first(size_));
  in.get_floats("terminated", std::span<float>(terminated_).first(size_));
}

}  // namespace xplore
