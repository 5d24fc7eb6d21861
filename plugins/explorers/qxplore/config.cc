// SPDX-License-Identifier: MIT
// qxplore-v1's parameter schema and its reading into a Config.
#include "config.h"

namespace xplore::qxplore {

ParamSchema make_schema() {
  ParamSchema s;
  s.add_string("reward", "td_abs",
               "what Qx maximises: \"td_abs\" |delta| of the learner (the paper), \"td_signed\" -delta, "
               "\"reward_prediction\" |r - r_hat(s,a)| of a 1-step reward predictor, \"rnd\" RND's error of s'")
      .one_of({"td_abs", "td_signed", "reward_prediction", "rnd"});
  s.add_bool("single_policy", false,
             "ablation: one actor, no Qx; the learner trains on r + rx_scale * r_x with r_x the TD error of a V(s)");
  s.add_real("ratio_q", 0.75, "R_Q: share of the learner's batch drawn from its own actor's stream").range(0.0, 1.0);
  s.add_real("ratio_qx", 0.75, "R_Qx: share of Qx's batch drawn from the Qx actor's stream").range(0.0, 1.0);
  s.add_real("rx_scale", 1.0, "r_x is multiplied by this before Qx (or the single policy) sees it").range(0.0, 1e6);

  // behaviour noise, the SDK's (the options of epsilon_greedy-v1), for each actor on its own
  ActionNoise::add_to_schema(s);

  // the auxiliary network of the ablations
  s.add_int("aux_hidden", 64, "units per hidden layer of the reward predictor or V(s)").range(1, 8192);
  s.add_int("aux_layers", 2, "hidden ReLU layers of the reward predictor or V(s)").range(1, 16);
  s.add_real("aux_lr", 1e-3, "Adam learning rate of the reward predictor or V(s)").range(1e-9, 1.0);
  s.add_real("aux_gamma", 0.99, "discount of V(s)'s TD target (single_policy)").range(0.0, 1.0);
  s.add_real("aux_tau", 0.005, "polyak factor of V(s)'s target network (single_policy)").range(0.0, 1.0);

  // the RND ablation's networks (RND's own sizes by default)
  s.add_int("rnd_hidden", 256, "units per hidden layer of RND's target and predictor (reward = \"rnd\")")
      .range(1, 8192);
  s.add_int("rnd_layers", 2, "hidden layers of RND's target and predictor").range(1, 16);
  s.add_int("rnd_output", 512, "width of RND's embedding").range(1, 8192);
  s.add_real("rnd_lr", 1e-4, "Adam learning rate of RND's predictor").range(1e-9, 1.0);

  s.add_table("qx", "learner settings of Qx that differ from [learner] (e.g. [explorer.qx] lr = 1e-4)");
  return s;
}

Config config_from_params(const Params& p) {
  Config c;
  const std::string& reward = p.get_string("reward");
  if (reward == "td_abs") c.reward = RewardKind::td_abs;
  else if (reward == "td_signed") c.reward = RewardKind::td_signed;
  else if (reward == "reward_prediction") c.reward = RewardKind::reward_prediction;
  else if (reward == "rnd") c.reward = RewardKind::rnd;
  else
    throw ParamError("reward",
                     "unknown reward \"" + reward + "\"; expected td_abs, td_signed, reward_prediction or rnd");
  c.single_policy = p.get_bool("single_policy");
  if (c.single_policy && (c.reward == RewardKind::reward_prediction || c.reward == RewardKind::rnd))
    throw ParamError("single_policy", "single_policy uses the TD error of V(s); it takes reward = \"td_abs\" or "
                                      "\"td_signed\", not \"" + reward + "\"");
  c.ratio_q = p.get_real("ratio_q");
  c.ratio_qx = p.get_real("ratio_qx");
  c.rx_scale = p.get_real("rx_scale");

  c.noise = ActionNoise::config_from(p);

  c.aux.hidden = static_cast<int>(p.get_int("aux_hidden"));
  c.aux.layers = static_cast<int>(p.get_int("aux_layers"));
  c.aux.lr = p.get_real("aux_lr");
  c.aux.gamma = p.get_real("aux_gamma");
  c.aux.tau = p.get_real("aux_tau");

  c.rnd.hidden = static_cast<int>(p.get_int("rnd_hidden"));
  c.rnd.layers = static_cast<int>(p.get_int("rnd_layers"));
  c.rnd.output = static_cast<int>(p.get_int("rnd_output"));
  c.rnd.lr = static_cast<float>(p.get_real("rnd_lr"));

  c.qx = p.get_table("qx");
  return c;
}

const char* reward_name(RewardKind kind) {
  switch (kind) {
    case RewardKind::td_abs: return "td_abs";
    case RewardKind::td_signed: return "td_signed";
    case RewardKind::reward_prediction: return "reward_prediction";
    case RewardKind::rnd: return "rnd";
  }
  return "?";
}

}  // namespace xplore::qxplore
