// SPDX-License-Identifier: MIT
// Minibatches mixed from two replay streams by a fixed ratio (R_Q, R_Qx).
#pragma once

#include <cstddef>

#include "xplore/batch.h"
#include "xplore/replay.h"
#include "xplore/rng.h"

namespace xplore::qxplore {

// Rows of a batch of `rows` that come from the owner's stream: round(share * rows).
std::size_t own_rows(double share, std::size_t rows);

// Fills `batch`: its first own_rows(share, size) rows uniformly from `own`, the rest
// uniformly from `other`. Both streams must hold a transition where rows are asked of them.
void sample_mixed(const ReplayBuffer& own, const ReplayBuffer& other, double share, Rng& rng, Batch& batch);

}  // namespace xplore::qxplore
