// SPDX-License-Identifier: MIT
// Registration of the td3_cem plugin: one learner component, td3_cem-v1.
#include "xplore/plugin.h"

#include "td3_cem.h"

XPLORE_PLUGIN("td3_cem", "1.0.0", registry) {
  registry.add_learner(xplore::td3_cem::kComponentId,
                       "TD3 (twin critics, target smoothing, soft targets) with a CEM policy over Q1, or a tanh actor",
                       xplore::td3_cem::make_schema(), &xplore::td3_cem::make_learner);
}
