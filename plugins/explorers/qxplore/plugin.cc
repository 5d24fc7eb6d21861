// SPDX-License-Identifier: MIT
// Registration of the qxplore-v1 explorer.
#include <memory>

#include "config.h"
#include "qxplore.h"
#include "xplore/plugin.h"

XPLORE_PLUGIN("qxplore", "1.0.0", registry) {
  using namespace xplore;
  using namespace xplore::qxplore;

  registry.add_explorer(kComponentId,
                        "QXplore: a second learner Qx maximises the primary learner's TD error; two actors, mixed "
                        "replay",
                        make_schema(), [](const Params& p, const ExplorerContext& ctx) -> std::unique_ptr<Explorer> {
                          return std::make_unique<QXplore>(config_from_params(p), ctx);
                        });
}
