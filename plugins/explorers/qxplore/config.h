// SPDX-License-Identifier: MIT
// qxplore-v1's settings: the parameter schema and the Config read from validated values.
#pragma once

#include <cstdint>
#include <string>

#include "xplore/action_noise.h"
#include "xplore/bonus/rnd.h"
#include "xplore/config_schema.h"
#include "xplore/params.h"

namespace xplore::qxplore {

// The component id this explorer registers under.
inline constexpr const char* kComponentId = "qxplore-v1";

// What Qx is trained to maximise (or, with a single policy, what is added to r).
enum class RewardKind {
  td_abs,             // |delta| of the primary learner (the paper's method)
  td_signed,          // -delta of the primary learner (ablation)
  reward_prediction,  // |r - r_hat(s, a)| of a 1-step reward predictor (ablation)
  rnd,                // random network distillation error of s' (ablation)
};

// The small network of the ablations: the reward predictor or V(s).
struct AuxConfig {
  int hidden = 64;
  int layers = 2;
  double lr = 1e-3;
  double gamma = 0.99;  // V(s) only
  double tau = 0.005;   // V(s) only
  int threads = 1;      // for the matrix products: the run's budget, from the context
};

struct Config {
  RewardKind reward = RewardKind::td_abs;
  bool single_policy = false;
  double ratio_q = 0.75;   // share of Q's batch drawn from Q's own stream
  double ratio_qx = 0.75;  // share of Qx's batch drawn from Qx's own stream
  double rx_scale = 1.0;   // r_x is multiplied by this before use
  NoiseConfig noise;  // both actors' behaviour noise, the SDK's (epsilon_greedy-v1's options)
  AuxConfig aux;
  bonus::RndConfig rnd;
  Params qx;  // learner settings of Qx that differ from [learner]
};

// The parameters a manifest may set for qxplore-v1, each bound to its Config field;
// reading throws ParamError for combinations a range cannot express.
const ConfigSchema<Config>& config_schema();
inline ParamSchema make_schema() { return config_schema().schema(); }
inline Config config_from_params(const Params& p) { return config_schema().read(p); }

// The manifest spelling of a reward kind ("td_abs", ...).
const char* reward_name(RewardKind kind);

}  // namespace xplore::qxplore
