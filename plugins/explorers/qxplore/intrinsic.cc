// SPDX-License-Identifier: MIT
// make_intrinsic: the r_x source a Config asks for.
#include "intrinsic.h"

#include "learner_td.h"
#include "reward_prediction.h"
#include "rnd_error.h"
#include "value_td.h"

namespace xplore::qxplore {

std::unique_ptr<IntrinsicReward> make_intrinsic(const Config& config, const ExplorerContext& context, Rng init) {
  const bool signed_error = config.reward == RewardKind::td_signed;
  // the auxiliary networks share the run's thread budget
  AuxConfig aux = config.aux;
  aux.threads = context.threads;
  bonus::RndConfig rnd = config.rnd;
  rnd.threads = context.threads;
  if (config.single_policy) return std::make_unique<ValueTdError>(context.spec, aux, signed_error, init);
  if (config.reward == RewardKind::reward_prediction)
    return std::make_unique<RewardPredictionError>(context.spec, aux, init);
  if (config.reward == RewardKind::rnd) return std::make_unique<RndError>(context.spec, rnd, init);
  return std::make_unique<LearnerTdError>(context.learner, signed_error);
}

}  // namespace xplore::qxplore
