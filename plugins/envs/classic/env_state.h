// SPDX-License-Identifier: MIT
// Shared pieces of the classic envs: their mid-episode state and seeding helpers (the
// episode protocol itself is the SDK's EpisodeGuard).
#pragma once

#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string_view>
#include <utility>
#include <vector>

#include "xplore/archive.h"
#include "xplore/episode_guard.h"
#include "xplore/rng.h"

namespace xplore::classic {

// An env's whole mid-episode state: its stream, its episode guard and its physical state,
// each quantity under its own name (so none can be restored into another).
inline void save_env_state(ArchiveWriter& out, const Rng& rng, const EpisodeGuard& episode,
                           std::initializer_list<std::pair<std::string_view, double>> state) {
  out.put_rng("rng", rng);
  episode.save(out);
  for (const auto& [name, value] : state) out.put_f64(name, value);
}

// Restores what save_env_state wrote into the named places; reads everything before
// changing anything, so an archive that lacks a name leaves the env as it was.
inline void load_env_state(const ArchiveReader& in, Rng& rng, EpisodeGuard& episode,
                           std::initializer_list<std::pair<std::string_view, double*>> state) {
  Rng saved_rng;
  in.get_rng("rng", saved_rng);
  EpisodeGuard saved_episode = episode;
  saved_episode.load(in);
  std::vector<double> values;
  for (const auto& entry : state) values.push_back(in.get_f64(entry.first));
  rng = saved_rng;
  episode = saved_episode;
  std::size_t i = 0;
  for (const auto& entry : state) *entry.second = values[i++];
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
