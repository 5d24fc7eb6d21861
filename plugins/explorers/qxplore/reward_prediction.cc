// SPDX-License-Identifier: MIT
// RewardPredictionError: the predictor's error as r_x, and its regression step.
#include "reward_prediction.h"

#include <cmath>

namespace xplore::qxplore {

RewardPredictionError::RewardPredictionError(const EnvSpec& spec, const AuxConfig& config, Rng init)
    : encoder_(spec.action),
      predictor_(static_cast<int>(spec.observation.dim()) + ActionEncoder(spec.action).dim(), config, init,
                 /*with_target=*/false) {}

void RewardPredictionError::compute(const Batch& batch, std::span<float> out) {
  pack_obs_action(batch, encoder_, input_);
  const auto r_hat = predictor_.predict(input_.data(), static_cast<int>(batch.size()));
  const auto r = batch.reward();
  for (std::size_t i = 0; i < batch.size(); ++i) out[i] = std::fabs(r[i] - r_hat[i]);
}

void RewardPredictionError::train(const Batch& learner_batch, const Batch& rx_batch) {
  (void)rx_batch;
  pack_obs_action(learner_batch, encoder_, input_);
  loss_.add(predictor_.fit(input_.data(), learner_batch.reward().data(), static_cast<int>(learner_batch.size())));
}

void RewardPredictionError::report(Metrics& out) {
  out.add("predictor_loss", loss_.mean());
  loss_.reset();
}

void RewardPredictionError::save(ArchiveWriter& out) const {
  predictor_.save(out, "predictor");
  loss_.save(out, "predictor_loss");
}

void RewardPredictionError::load(const ArchiveReader& in) {
  predictor_.load(in, "predictor");
  loss_.load(in, "predictor_loss");
}

}  // namespace xplore::qxplore
