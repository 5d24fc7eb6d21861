// SPDX-License-Identifier: MIT
// Per-actor training episode counters: episodes, true ends (goals) and recent returns.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

#include "xplore/archive.h"

namespace xplore::qxplore {

// Counts one actor's training episodes from the transitions the kernel reports.
class EpisodeStats {
 public:
  // Adds one transition of this actor's episode.
  void observe(float reward, bool terminated, bool truncated);
  // Episodes finished so far.
  std::uint64_t episodes() const { return episodes_; }
  // Episodes that ended with terminated = true (on MountainCar: the goal was reached).
  std::uint64_t terminated() const { return terminated_; }
  // Mean return of the last (up to) kRecent finished episodes; 0 before the first.
  double recent_return() const;

  // Writes the counters, the running return and the recent returns under "name/".
  void save(ArchiveWriter& out, std::string_view name) const;
  // Restores what save() wrote.
  void load(const ArchiveReader& in, std::string_view name);

  // How many finished episodes recent_return() averages.
  static constexpr std::size_t kRecent = 10;

 private:
  double current_ = 0;
  std::uint64_t episodes_ = 0, terminated_ = 0;
  std::array<double, kRecent> recent_{};
};

}  // namespace xplore::qxplore
