// SPDX-License-Identifier: MIT
// qxplore-v1's parameter schema and its reading into a Config.
#include "config.h"

namespace xplore::qxplore {

namespace {
const ChoiceNames<RewardKind> kRewardNames = {{"td_abs", RewardKind::td_abs},
                                              {"td_signed", RewardKind::td_signed},
                                              {"reward_prediction", RewardKind::reward_prediction},
                                              {"rnd", RewardKind::rnd}};
}  // namespace

const ConfigSchema<Config>& config_schema() {
  static const ConfigSchema<Config> schema = [] {
    ConfigSchema<Config> s;
    s.add_choice("reward", &Config::reward, kRewardNames,
                 "what Qx maximises: \"td_abs\" |delta| of the learner (the paper), \"td_signed\" -delta, "
                 "\"reward_prediction\" |r - r_hat(s,a)| of a 1-step reward predictor, \"rnd\" RND's error of s'");
    s.add("single_policy", &Config::single_policy,
          "ablation: one actor, no Qx; the learner trains on r + rx_scale * r_x with r_x the TD error of a V(s)");
    s.add("ratio_q", &Config::ratio_q, "R_Q: share of the learner's batch drawn from its own actor's stream")
        .range(0.0, 1.0);
    s.add("ratio_qx", &Config::ratio_qx, "R_Qx: share of Qx's batch drawn from the Qx actor's stream").range(0.0, 1.0);
    s.add("rx_scale", &Config::rx_scale, "r_x is multiplied by this before Qx (or the single policy) sees it")
        .range(0.0, 1e6);

    // behaviour noise, the SDK's (the options of epsilon_greedy-v1), for each actor on its own
    s.include(ActionNoise::config_schema(), [](Config& c) -> NoiseConfig& { return c.noise; });

    // the auxiliary network of the ablations
    s.add("aux_hidden", [](Config& c) -> int& { return c.aux.hidden; },
          "units per hidden layer of the reward predictor or V(s)")
        .range(1, 8192);
    s.add("aux_layers", [](Config& c) -> int& { return c.aux.layers; }, "hidden ReLU layers of the reward predictor or V(s)")
        .range(1, 16);
    s.add("aux_lr", [](Config& c) -> double& { return c.aux.lr; }, "Adam learning rate of the reward predictor or V(s)")
        .range(1e-9, 1.0);
    s.add("aux_gamma", [](Config& c) -> double& { return c.aux.gamma; }, "discount of V(s)'s TD target (single_policy)")
        .range(0.0, 1.0);
    s.add("aux_tau", [](Config& c) -> double& { return c.aux.tau; },
          "polyak factor of V(s)'s target network (single_policy)")
        .range(0.0, 1.0);

    // the RND ablation's networks (RND's own sizes by default)
    s.include(bonus::rnd_config_schema("rnd_"), [](Config& c) -> bonus::RndConfig& { return c.rnd; });

    s.add("qx", &Config::qx, "learner settings of Qx that differ from [learner] (e.g. [explorer.qx] lr = 1e-4)");

    s.check([](const Config& c) {
      if (c.single_policy && (c.reward == RewardKind::reward_prediction || c.reward == RewardKind::rnd))
        throw ParamError("single_policy", std::string("single_policy uses the TD error of V(s); it takes reward = "
                                                      "\"td_abs\" or \"td_signed\", not \"") +
                                              reward_name(c.reward) + "\"");
    });
    return s;
  }();
  return schema;
}

const char* reward_name(RewardKind kind) { return choice_name(kRewardNames, kind); }

}  // namespace xplore::qxplore
