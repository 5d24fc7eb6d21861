// SPDX-License-Identifier: MIT
// Shared explorer helpers.
#include "xplore/explorer.h"

#include <set>

namespace xplore {

std::string check_actor_names(const Explorer& explorer) {
  const int actors = explorer.num_actors();
  if (actors < 2) return "";
  std::set<std::string> names;
  for (int i = 0; i < actors; ++i) {
    const std::string name = explorer.actor_name(i);
    const bool plain = !name.empty() && name.find_first_of(",/\"' \t\r\n") == std::string::npos;
    if (!plain || !names.insert(name).second)
      return "actor_name(" + std::to_string(i) + ") is '" + name +
             "': expected a name of its own without ',', '/', quotes or spaces";
  }
  return "";
}

void sample_uniform(const ReplayBuffer& stream, Rng& rng, Batch& batch) {
  stream.sample(rng, 0, batch.size(), batch);
}

}  // namespace xplore
