// SPDX-License-Identifier: MIT
// Network inputs for the ablations' networks: observations and encoded actions.
#pragma once

#include <vector>

#include "xplore/batch.h"
#include "xplore/space.h"

namespace xplore::qxplore {

// Box actions are mapped to [-1, 1] by their bounds; a Discrete index becomes one-hot.
class ActionEncoder {
 public:
  ActionEncoder() = default;
  explicit ActionEncoder(const Space& action_space);
  // Floats of one encoded action.
  int dim() const { return dim_; }
  // Encodes one action (action space layout) into dim() floats.
  void encode(const float* action, float* out) const;

 private:
  bool discrete_ = false;
  int dim_ = 0;
  std::vector<float> offset_, scale_;
};

// Writes rows of [obs, encoded action] for every row of `batch` into `out`, which grows
// to fit (once, then reused).
void pack_obs_action(const Batch& batch, const ActionEncoder& encoder, std::vector<float>& out);

}  // namespace xplore::qxplore
