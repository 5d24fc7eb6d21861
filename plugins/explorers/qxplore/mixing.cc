// SPDX-License-Identifier: MIT
// sample_mixed: the split of a batch between two streams.
#include "mixing.h"

#include <algorithm>
#include <cmath>

namespace xplore::qxplore {

std::size_t own_rows(double share, std::size_t rows) {
  const double n = std::round(std::clamp(share, 0.0, 1.0) * static_cast<double>(rows));
  return std::min(rows, static_cast<std::size_t>(n));
}

void sample_mixed(const ReplayBuffer& own, const ReplayBuffer& other, double share, Rng& rng, Batch& batch) {
  const std::size_t mine = own_rows(share, batch.size());
  if (mine > 0) own.sample(rng, 0, mine, batch);
  if (mine < batch.size()) other.sample(rng, mine, batch.size() - mine, batch);
}

}  // namespace xplore::qxplore
