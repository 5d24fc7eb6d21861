// SPDX-License-Identifier: MIT
// A replay stream: a fixed-capacity ring of transitions, sampled uniformly.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "xplore/archive.h"
#include "xplore/batch.h"
#include "xplore/rng.h"

namespace xplore {

class ReplayBuffer {
 public:
  ReplayBuffer(std::size_t capacity, std::size_t obs_dim, std::size_t act_dim);

  // Bytes the buffer holds at full capacity (allocated up front by the constructor).
  static std::size_t bytes_for(std::size_t capacity, std::size_t obs_dim, std::size_t act_dim);

  void add(std::span<const float> obs, std::span<const float> action, float reward,
           std::span<const float> next_obs, bool terminated);

  std::size_t size() const { return size_; }
  std::size_t capacity() const { return capacity_; }
  std::size_t obs_dim() const { return obs_dim_; }
  std::size_t act_dim() const { return act_dim_; }
  // Transitions ever added (keeps counting past capacity).
  std::uint64_t total_added() const { return total_; }

  // Writes `count` uniformly drawn transitions into rows [first, first+count) of `batch`.
  // The batch must already have this buffer's dimensions; the buffer must not be empty.
  void sample(Rng& rng, std::size_t first, std::size_t count, Batch& batch) const;

  void save(ArchiveWriter& out) const;
  void load(const ArchiveReader& in);

 private:
  std::size_t capacity_, obs_dim_, act_dim_;
  std::size_t size_ = 0, next_ = 0;
  std::uint64_t total_ = 0;
  std::vector<float> obs_, action_, reward_, next_obs_, terminated_;
};

}  // namespace xplore
