// SPDX-License-Identifier: MIT
// Shared explorer helpers.
#include "xplore/explorer.h"

namespace xplore {

void sample_uniform(const ReplayBuffer& stream, Rng& rng, Batch& batch) {
  stream.sample(rng, 0, batch.size(), batch);
}

}  // namespace xplore
