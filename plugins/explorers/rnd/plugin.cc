// SPDX-License-Identifier: MIT
// Registration of the rnd-v1 explorer.
#include <memory>

#include "rnd_explorer.h"
#include "xplore/plugin.h"

XPLORE_PLUGIN("rnd", "1.0.0", registry) {
  using namespace xplore;
  using xplore::rnd::RndExplorer;

  registry.add_explorer("rnd-v1",
                        "One actor; random network distillation: r + beta * novelty of the next observation",
                        RndExplorer::schema(),
                        [](const Params& p, const ExplorerContext& ctx) -> std::unique_ptr<Explorer> {
                          return std::make_unique<RndExplorer>(RndExplorer::config_from(p), ctx);
                        });
}
