# ddqn: dueling double DQN over dense layers, one learner component (ddqn-v1).
xplore_add_plugin(ddqn SOURCES q_network.cc ddqn.cc plugin.cc)
xplore_add_conformance_tests(ddqn)
