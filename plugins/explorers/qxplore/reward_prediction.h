// SPDX-License-Identifier: MIT
// r_x from a 1-step reward predictor: |r - r_hat(s, a)| (the paper's ablation).
#pragma once

#include <vector>

#include "aux_net.h"
#include "encode.h"
#include "intrinsic.h"
#include "xplore/metrics.h"
#include "xplore/env.h"

namespace xplore::qxplore {

// An MLP over [s, a] regressed on the extrinsic reward; no bootstrapping, no lookahead.
class RewardPredictionError final : public IntrinsicReward {
 public:
  // Builds the predictor for the spec's spaces, initialised from `init`.
  RewardPredictionError(const EnvSpec& spec, const AuxConfig& config, Rng init);
  // Writes |r - r_hat(s, a)| per row.
  void compute(const Batch& batch, std::span<float> out) override;
  // One Adam step of r_hat(s, a) towards the learner batch's rewards (it stands in for Q,
  // so it learns from Q's data).
  void train(const Batch& learner_batch, const Batch& rx_batch) override;
  // Adds predictor_loss (mean since the last report, 0 if none).
  void report(Metrics& out) override;
  // Writes the networks, the Adam moments and the loss sums.
  void save(ArchiveWriter& out) const override;
  // Restores what save() wrote; throws ArchiveError on a shape mismatch.
  void load(const ArchiveReader& in) override;

 private:
  ActionEncoder encoder_;
  AuxNet predictor_;
  RunningAverage loss_;
  std::vector<float> input_;  // rows x (obs + encoded action)
};

}  // namespace xplore::qxplore
