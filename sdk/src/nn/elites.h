// SPDX-License-Identifier: MIT
// CEM's elite selection (internal to libxplore_sdk): the best k of each group's scores.
#pragma once

#include <cstddef>

namespace xplore::nn::detail {

// For each of `groups` groups of `samples` scores (group g's at scores[g * samples], none
// NaN): order[g * k + e] is the index in its group of the e-th best, best first, ties to the
// lower index (what a stable sort by descending score gives). With AVX2 (any instruction set
// but the baseline) eight groups go side by side, one in each lane, for k up to 8; the
// others one at a time by insertion. Both give the same order: comparisons only.
void elites_of_groups(const float* scores, std::size_t groups, std::size_t samples, std::size_t k, int* order);

}  // namespace xplore::nn::detail
