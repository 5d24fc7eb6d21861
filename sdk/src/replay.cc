// SPDX-License-Identifier: MIT
// Replay streams: a preallocated ring of transitions with uniform sampling.
#include "xplore/replay.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>

namespace xplore {

struct ReplayBuffer::Impl {
  std::size_t capacity_ = 0, obs_dim_ = 0, act_dim_ = 0;
  std::size_t size_ = 0, next_ = 0;
  std::uint64_t total_ = 0;
  std::vector<float> obs_, action_, reward_, next_obs_, terminated_;
};

XPLORE_PIMPL_MEMBERS_DEFAULT(ReplayBuffer);

ReplayBuffer::ReplayBuffer(std::size_t capacity, std::size_t obs_dim, std::size_t act_dim) {
  if (capacity == 0) throw std::invalid_argument("ReplayBuffer: capacity must be positive");
  Impl& d = *impl_;
  d.capacity_ = capacity;
  d.obs_dim_ = obs_dim;
  d.act_dim_ = act_dim;
  d.obs_.resize(capacity * obs_dim);
  d.next_obs_.resize(capacity * obs_dim);
  d.action_.resize(capacity * act_dim);
  d.reward_.resize(capacity);
  d.terminated_.resize(capacity);
}

std::size_t ReplayBuffer::size() const { return impl_->size_; }
std::size_t ReplayBuffer::capacity() const { return impl_->capacity_; }
std::size_t ReplayBuffer::obs_dim() const { return impl_->obs_dim_; }
std::size_t ReplayBuffer::act_dim() const { return impl_->act_dim_; }
std::uint64_t ReplayBuffer::total_added() const { return impl_->total_; }

std::size_t ReplayBuffer::bytes_for(std::size_t capacity, std::size_t obs_dim, std::size_t act_dim) {
  return capacity * (2 * obs_dim + act_dim + 2) * sizeof(float);
}

void ReplayBuffer::add(std::span<const float> obs, std::span<const float> action, float reward,
                       std::span<const float> next_obs, bool terminated) {
  Impl& d = *impl_;
  if (obs.size() != d.obs_dim_ || next_obs.size() != d.obs_dim_ || action.size() != d.act_dim_)
    throw std::invalid_argument("ReplayBuffer::add: expected obs " + std::to_string(d.obs_dim_) + " and action " +
                                std::to_string(d.act_dim_) + " floats, found " + std::to_string(obs.size()) + " and " +
                                std::to_string(action.size()));
  std::copy(obs.begin(), obs.end(), d.obs_.begin() + d.next_ * d.obs_dim_);
  std::copy(next_obs.begin(), next_obs.end(), d.next_obs_.begin() + d.next_ * d.obs_dim_);
  std::copy(action.begin(), action.end(), d.action_.begin() + d.next_ * d.act_dim_);
  d.reward_[d.next_] = reward;
  d.terminated_[d.next_] = terminated ? 1.0f : 0.0f;
  d.next_ = (d.next_ + 1) % d.capacity_;
  d.size_ = std::min(d.size_ + 1, d.capacity_);
  ++d.total_;
}

void ReplayBuffer::sample(Rng& rng, std::size_t first, std::size_t count, Batch& batch) const {
  const Impl& d = *impl_;
  if (d.size_ == 0) throw std::logic_error("ReplayBuffer::sample: the stream is empty");
  if (batch.obs_dim() != d.obs_dim_ || batch.act_dim() != d.act_dim_ || first + count > batch.size())
    throw std::invalid_argument("ReplayBuffer::sample: batch shape does not match the stream");
  for (std::size_t r = first; r < first + count; ++r) {
    const auto i = static_cast<std::size_t>(rng.integer(static_cast<std::int64_t>(d.size_)));
    std::memcpy(batch.obs(r).data(), d.obs_.data() + i * d.obs_dim_, d.obs_dim_ * sizeof(float));
    std::memcpy(batch.next_obs(r).data(), d.next_obs_.data() + i * d.obs_dim_, d.obs_dim_ * sizeof(float));
    std::memcpy(batch.action(r).data(), d.action_.data() + i * d.act_dim_, d.act_dim_ * sizeof(float));
    batch.reward()[r] = d.reward_[i];
    batch.terminated()[r] = d.terminated_[i];
  }
}

void ReplayBuffer::save(ArchiveWriter& out) const {
  const Impl& d = *impl_;
  const std::uint64_t shape[6] = {d.capacity_, d.obs_dim_, d.act_dim_, d.size_, d.next_, d.total_};
  out.put_u64s("shape", shape);
  // only the filled part is written
  out.put_floats("obs", std::span<const float>(d.obs_).first(d.size_ * d.obs_dim_));
  out.put_floats("next_obs", std::span<const float>(d.next_obs_).first(d.size_ * d.obs_dim_));
  out.put_floats("action", std::span<const float>(d.action_).first(d.size_ * d.act_dim_));
  out.put_floats("reward", std::span<const float>(d.reward_).first(d.size_));
  out.put_floats("terminated", std::span<const float>(d.terminated_).first(d.size_));
}

void ReplayBuffer::load(const ArchiveReader& in) {
  Impl& d = *impl_;
  std::uint64_t shape[6];
  in.get_u64s("shape", shape);
  if (shape[0] != d.capacity_ || shape[1] != d.obs_dim_ || shape[2] != d.act_dim_)
    throw ArchiveError("replay stream in the checkpoint has capacity " + std::to_string(shape[0]) + ", obs " +
                       std::to_string(shape[1]) + ", action " + std::to_string(shape[2]) + "; this run expects " +
                       std::to_string(d.capacity_) + ", " + std::to_string(d.obs_dim_) + ", " + std::to_string(d.act_dim_));
  d.size_ = shape[3];
  d.next_ = shape[4];
  d.total_ = shape[5];
  in.get_floats("obs", std::span<float>(d.obs_).first(d.size_ * d.obs_dim_));
  in.get_floats("next_obs", std::span<float>(d.next_obs_).first(d.size_ * d.obs_dim_));
  in.get_floats("action", std::span<float>(d.action_).first(d.size_ * d.act_dim_));
  in.get_floats("reward", std::span<float>(d.reward_).first(d.size_));
  in.get_floats("terminated", std::span<float>(d.terminated_).first(d.size_));
}

}  // namespace xplore
