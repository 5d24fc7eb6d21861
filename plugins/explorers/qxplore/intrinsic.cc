// make_intrinsic: the r_x source a Config asks for.
#include "intrinsic.h"

#include "learner_td.h"
#include "reward_prediction.h"
#include "rnd_error.h"
#include "value_td.h"

namespace xplore::qxplore {

std::unique_ptr<IntrinsicReward> make_intrinsic(const Config& config, const ExplorerContext& context, Rng init) {
  const bool signed_error = config.reward == RewardKind::td_signed;
  if (config.single_policy) return std::make_unique<ValueTdError>(context.spec, config.aux, signed_error, init);
  if (config.reward == RewardKind::reward_prediction)
    return std::make_unique<RewardPredictionError>(context.spec, config.aux, init);
  if (config.reward == RewardKind::rnd) return std::make_unique<RndError>(context.spec, config.rnd, init);
  return std::make_unique<LearnerTdError>(context.learner, signed_error);
}

}  // namespace xplore::qxplore
