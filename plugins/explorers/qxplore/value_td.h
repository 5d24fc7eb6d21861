// SPDX-License-Identifier: MIT
// r_x from the TD error of a state-value function V(s): the single-policy ablation.
#pragma once

#include <vector>

#include "aux_net.h"
#include "intrinsic.h"
#include "xplore/metrics.h"
#include "xplore/env.h"

namespace xplore::qxplore {

// V(s) trained by TD(0) on extrinsic reward from replay, with a soft target V'. Its
// error delta_V = V(s) - (r + gamma (1 - terminated) V'(s')) gives r_x = |delta_V| or,
// signed, -delta_V.
class ValueTdError final : public IntrinsicReward {
 public:
  // Builds V and V' over the spec's observations, initialised from `init`.
  ValueTdError(const EnvSpec& spec, const AuxConfig& config, bool signed_error, Rng init);
  // Writes r_x per row; also records the batch's mean V(s) for report().
  void compute(const Batch& batch, std::span<float> out) override;
  // One Adam step of V towards the TD(0) target on the learner's batch (its extrinsic
  // rewards), then V' <- (1 - tau) V' + tau V.
  void train(const Batch& learner_batch, const Batch& rx_batch) override;
  // Adds value_loss and value_mean (means since the last report, 0 if none).
  void report(Metrics& out) override;
  // Writes the networks, the Adam moments and the loss sums.
  void save(ArchiveWriter& out) const override;
  // Restores what save() wrote; throws ArchiveError on a shape mismatch.
  void load(const ArchiveReader& in) override;

 private:
  // y = r + gamma (1 - terminated) V'(s') into target_.
  void compute_targets(const Batch& batch);

  AuxConfig config_;
  bool signed_;
  AuxNet value_;
  RunningAverage loss_, value_mean_;
  std::vector<float> target_;  // rows
};

}  // namespace xplore::qxplore
