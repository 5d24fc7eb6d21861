// SPDX-License-Identifier: MIT
// r_x from the primary learner's TD error: |delta| (the paper) or -delta (ablation).
#pragma once

#include "intrinsic.h"
#include "xplore/learner.h"

namespace xplore::qxplore {

// Asks the learner for delta = Q(s,a) - (r + gamma (1 - terminated) Q'(s', pi(s'))) from
// its current networks and targets; works with any Learner that implements td_error.
class LearnerTdError final : public IntrinsicReward {
 public:
  // `learner` must outlive this object; `signed_error` selects -delta over |delta|.
  LearnerTdError(Learner* learner, bool signed_error);
  // Writes |delta| (or -delta) of the learner per row.
  void compute(const Batch& batch, std::span<float> out) override;

 private:
  Learner* learner_;
  bool signed_;
};

}  // namespace xplore::qxplore
