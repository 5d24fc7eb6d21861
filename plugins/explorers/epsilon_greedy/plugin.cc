// SPDX-License-Identifier: MIT
// Registration of the epsilon_greedy-v1 explorer.
#include <memory>

#include "epsilon_greedy.h"
#include "xplore/plugin.h"

XPLORE_PLUGIN("epsilon_greedy", "1.0.0", registry) {
  using namespace xplore;
  using xplore::epsilon_greedy::EpsilonGreedy;

  registry.add_explorer("epsilon_greedy-v1",
                        "One actor: the learner's greedy action plus Gaussian noise, or epsilon-greedy random actions",
                        EpsilonGreedy::schema(),
                        [](const Params& p, const ExplorerContext& ctx) -> std::unique_ptr<Explorer> {
                          return std::make_unique<EpsilonGreedy>(EpsilonGreedy::config_from(p), ctx);
                        });
}
