// SPDX-License-Identifier: MIT
// Registration of the ddqn plugin: one learner component, ddqn-v1.
#include "xplore/plugin.h"

#include "ddqn.h"

XPLORE_PLUGIN("ddqn", "1.0.0", registry) {
  registry.add_learner(xplore::ddqn::kComponentId,
                       "Dueling double DQN for Discrete actions, dense or with a conv trunk for image observations (Huber loss, RMSProp or Adam)",
                       xplore::ddqn::make_schema(), &xplore::ddqn::make_learner);
}
