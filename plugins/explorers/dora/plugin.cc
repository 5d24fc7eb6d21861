// SPDX-License-Identifier: MIT
// Registration of the dora-v1 explorer.
#include <memory>

#include "dora_explorer.h"
#include "xplore/plugin.h"

XPLORE_PLUGIN("dora", "1.0.0", registry) {
  using namespace xplore;
  using xplore::dora::DoraExplorer;

  registry.add_explorer("dora-v1",
                        "One actor; DORA E-values: r + beta / sqrt(-ln E(s, a) + 0.01), E learned SARSA-style",
                        DoraExplorer::schema(),
                        [](const Params& p, const ExplorerContext& ctx) -> std::unique_ptr<Explorer> {
                          return std::make_unique<DoraExplorer>(DoraExplorer::config_from(p), ctx);
                        });
}
