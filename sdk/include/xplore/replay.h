// SPDX-License-Identifier: MIT
// A replay stream: a fixed-capacity ring of transitions, sampled uniformly.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "xplore/archive.h"
#include "xplore/batch.h"
#include "xplore/pimpl.h"
#include "xplore/rng.h"

namespace xplore {

class ReplayBuffer {
 public:
  ReplayBuffer(std::size_t capacity, std::size_t obs_dim, std::size_t act_dim);
  XPLORE_PIMPL_MEMBERS(ReplayBuffer);

  // Bytes the buffer holds at full capacity (allocated up front by the constructor).
  static std::size_t bytes_for(std::size_t capacity, std::size_t obs_dim, std::size_t act_dim);

  void add(std::span<const float> obs, std::span<const float> action, float reward,
           std::span<const float> next_obs, bool terminated);

  std::size_t size() const;
  std::size_t capacity() const;
  std::size_t obs_dim() const;
  std::size_t act_dim() const;
  // Transitions ever added (keeps counting past capacity).
  std::uint64_t total_added() const;

  // Writes `count` uniformly drawn transitions into rows [first, first+count) of `batch`.
  // The batch must already have this buffer's dimensions; the buffer must not be empty.
  void sample(Rng& rng, std::size_t first, std::size_t count, Batch& batch) const;

  void save(ArchiveWriter& out) const;
  void load(const ArchiveReader& in);

 private:
  struct Impl;  // the ring's columns and counters (src/replay.cc)
  Pimpl<Impl> impl_;
};

}  // namespace xplore
