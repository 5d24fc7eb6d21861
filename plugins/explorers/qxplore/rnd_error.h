// SPDX-License-Identifier: MIT
// r_x from random network distillation: Qx trained on RND's novelty (the paper's ablation).
#pragma once

#include "intrinsic.h"
#include "xplore/metrics.h"
#include "xplore/bonus/rnd.h"
#include "xplore/env.h"

namespace xplore::qxplore {

// RND's prediction error of the next observation (normalised by the running statistics
// of every actor's next observations) as r_x; the predictor learns from Qx's batch.
class RndError final : public IntrinsicReward {
 public:
  // Builds RND's target and predictor over the spec's observations from `init`.
  RndError(const EnvSpec& spec, const bonus::RndConfig& config, Rng init);
  // Writes RND's error of each row's next observation.
  void compute(const Batch& batch, std::span<float> out) override;
  // One predictor step on the next observations of the batch r_x was computed on.
  void train(const Batch& learner_batch, const Batch& rx_batch) override;
  // Adds the next observation to RND's observation normaliser.
  void observe(std::span<const float> next_obs) override;
  // Adds rnd_loss (the mean predictor loss since the last report, 0 if none).
  void report(Metrics& out) override;
  // Writes the networks, the Adam moments and the loss sums.
  void save(ArchiveWriter& out) const override;
  // Restores what save() wrote; throws ArchiveError on a shape mismatch.
  void load(const ArchiveReader& in) override;

 private:
  bonus::RndBonus rnd_;
  RunningAverage loss_;
};

}  // namespace xplore::qxplore
