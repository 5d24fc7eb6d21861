// SPDX-License-Identifier: MIT
// Did-you-mean suggestions for unknown keys and ids.
#pragma once

#include <string>
#include <vector>

namespace xplore::kernel {

// Edit distance (insertions, deletions, substitutions), case-insensitive.
int edit_distance(const std::string& a, const std::string& b);

// The closest candidate if it is close enough to be a likely typo, else empty.
std::string closest_match(const std::string& word, const std::vector<std::string>& candidates);

// " (did you mean 'x'?)" or "".
std::string did_you_mean(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace xplore::kernel
