// SPDX-License-Identifier: MIT
// What env.h declares out of line: the usage error's identity and the check of an env's
// episode measure names.
#include "xplore/env.h"

#include <set>

namespace xplore {

EnvUsageError::~EnvUsageError() = default;

std::string check_measure_names(const std::vector<std::string>& names) {
  constexpr std::size_t kLongest = 48;
  std::set<std::string> seen;
  for (std::size_t i = 0; i < names.size(); ++i) {
    const std::string& n = names[i];
    const std::string which = "episode measure " + std::to_string(i) + " '" + n + "'";
    if (n.empty() || n[0] < 'a' || n[0] > 'z') return which + ": expected a name starting with a lower-case letter";
    for (char c : n)
      if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_'))
        return which + ": expected only lower-case letters, digits and '_'";
    if (n.size() > kLongest) return which + ": longer than " + std::to_string(kLongest) + " characters";
    if (!seen.insert(n).second) return which + ": named twice";
  }
  return "";
}

}  // namespace xplore
