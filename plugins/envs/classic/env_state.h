// SPDX-License-Identifier: MIT
// Shared pieces of the classic envs: their mid-episode state and seeding helpers (the
// episode protocol itself is the SDK's EpisodeGuard).
#pragma once

#include <cstdint>
#include <optional>
#include <span>

#include "xplore/archive.h"
#include "xplore/episode_guard.h"
#include "xplore/rng.h"

namespace xplore::classic {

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

}  // namespace xplore::classic
