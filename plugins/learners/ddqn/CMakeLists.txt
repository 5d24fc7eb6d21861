# SPDX-License-Identifier: MIT
# ddqn: dueling double DQN (dense, or with a conv trunk for images), one learner component (ddqn-v1).
xplore_add_plugin(ddqn SOURCES q_network.cc ddqn.cc plugin.cc)
xplore_add_conformance_tests(ddqn)
