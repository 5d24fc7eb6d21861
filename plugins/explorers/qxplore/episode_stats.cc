// SPDX-License-Identifier: MIT
// EpisodeStats: counting episodes and keeping the last returns in a fixed ring.
#include "episode_stats.h"

#include <algorithm>
#include <string>

namespace xplore::qxplore {

void EpisodeStats::observe(float reward, bool terminated, bool truncated) {
  current_ += reward;
  if (!terminated && !truncated) return;
  recent_[episodes_ % kRecent] = current_;
  ++episodes_;
  if (terminated) ++terminated_;
  current_ = 0;
}

double EpisodeStats::recent_return() const {
  const std::size_t n = static_cast<std::size_t>(std::min<std::uint64_t>(episodes_, kRecent));
  if (n == 0) return 0.0;
  double sum = 0;
  for (std::size_t i = 0; i < n; ++i) sum += recent_[i];
  return sum / static_cast<double>(n);
}

void EpisodeStats::save(ArchiveWriter& out, std::string_view name) const {
  const std::string n(name);
  out.put_u64(n + "/episodes", episodes_);
  out.put_u64(n + "/terminated", terminated_);
  out.put_f64(n + "/current", current_);
  out.put_doubles(n + "/recent", recent_);
}

void EpisodeStats::load(const ArchiveReader& in, std::string_view name) {
  const std::string n(name);
  const std::uint64_t episodes = in.get_u64(n + "/episodes");
  const std::uint64_t terminated = in.get_u64(n + "/terminated");
  const double current = in.get_f64(n + "/current");
  in.get_doubles(n + "/recent", recent_);
  episodes_ = episodes;
  terminated_ = terminated;
  current_ = current;
}

}  // namespace xplore::qxplore
