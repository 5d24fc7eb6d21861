// SPDX-License-Identifier: MIT
// LearnerTdError: the learner's signed TD error, turned into r_x.
#include "learner_td.h"

#include <cmath>
#include <stdexcept>

namespace xplore::qxplore {

LearnerTdError::LearnerTdError(Learner* learner, bool signed_error) : learner_(learner), signed_(signed_error) {
  if (learner_ == nullptr) throw std::invalid_argument("qxplore-v1: the context has no learner");
}

void LearnerTdError::compute(const Batch& batch, std::span<float> out) {
  learner_->td_error(batch, out);
  // better-than-expected outcomes (delta < 0) give a positive signed r_x
  if (signed_) {
    for (float& d : out) d = -d;
  } else {
    for (float& d : out) d = std::fabs(d);
  }
}

}  // namespace xplore::qxplore
