// SPDX-License-Identifier: MIT
// ActionEncoder and the [obs, action] packing of a batch.
#include "encode.h"

#include <algorithm>
#include <cmath>

namespace xplore::qxplore {

ActionEncoder::ActionEncoder(const Space& action_space) : discrete_(action_space.is_discrete()) {
  if (discrete_) {
    dim_ = static_cast<int>(action_space.n());
    return;
  }
  dim_ = static_cast<int>(action_space.dim());
  offset_.resize(dim_);
  scale_.resize(dim_);
  for (int j = 0; j < dim_; ++j) {
    const float lo = action_space.low()[j], hi = action_space.high()[j];
    const bool finite = std::isfinite(lo) && std::isfinite(hi) && hi > lo;
    offset_[j] = finite ? 0.5f * (hi + lo) : 0.0f;
    scale_[j] = finite ? 0.5f * (hi - lo) : 1.0f;
  }
}

void ActionEncoder::encode(const float* action, float* out) const {
  if (discrete_) {
    std::fill(out, out + dim_, 0.0f);
    const int index = std::clamp(static_cast<int>(std::lround(action[0])), 0, dim_ - 1);
    out[index] = 1.0f;
    return;
  }
  for (int j = 0; j < dim_; ++j) out[j] = std::clamp((action[j] - offset_[j]) / scale_[j], -1.0f, 1.0f);
}

void pack_obs_action(const Batch& batch, const ActionEncoder& encoder, std::vector<float>& out) {
  const std::size_t obs_dim = batch.obs_dim(), in = obs_dim + static_cast<std::size_t>(encoder.dim());
  out.resize(batch.size() * in);
  for (std::size_t r = 0; r < batch.size(); ++r) {
    const auto obs = batch.obs(r);
    std::copy(obs.begin(), obs.end(), out.begin() + static_cast<std::ptrdiff_t>(r * in));
    encoder.encode(batch.action(r).data(), out.data() + r * in + obs_dim);
  }
}

}  // namespace xplore::qxplore
