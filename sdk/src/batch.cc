// SPDX-License-Identifier: MIT
// Batch buffers: sized once and reused.
#include "xplore/batch.h"

namespace xplore {

void Batch::resize(std::size_t size, std::size_t obs_dim, std::size_t act_dim) {
  size_ = size;
  obs_dim_ = obs_dim;
  act_dim_ = act_dim;
  obs_.assign(size * obs_dim, 0.0f);
  next_obs_.assign(size * obs_dim, 0.0f);
  action_.assign(size * act_dim, 0.0f);
  reward_.assign(size, 0.0f);
  terminated_.assign(size, 0.0f);
}

}  // namespace xplore
