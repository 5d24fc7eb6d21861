// SPDX-License-Identifier: MIT
// ValueTdError: V(s)'s TD error as r_x, and its TD(0) step.
#include "value_td.h"

#include <cmath>

namespace xplore::qxplore {

ValueTdError::ValueTdError(const EnvSpec& spec, const AuxConfig& config, bool signed_error, Rng init)
    : config_(config),
      signed_(signed_error),
      value_(static_cast<int>(spec.observation.dim()), config, init, /*with_target=*/true) {}

void ValueTdError::compute_targets(const Batch& batch) {
  const int rows = static_cast<int>(batch.size());
  target_.resize(batch.size());  // grows once, then reused
  const auto v_next = value_.predict_target(batch.next_obs_data(), rows);
  const auto r = batch.reward();
  const auto term = batch.terminated();
  const float gamma = static_cast<float>(config_.gamma);
  for (int i = 0; i < rows; ++i) target_[i] = r[i] + gamma * (1.0f - term[i]) * v_next[i];
}

void ValueTdError::compute(const Batch& batch, std::span<float> out) {
  compute_targets(batch);
  const auto v = value_.predict(batch.obs_data(), static_cast<int>(batch.size()));
  double sum = 0;
  for (std::size_t i = 0; i < batch.size(); ++i) {
    const float delta = v[i] - target_[i];
    out[i] = signed_ ? -delta : std::fabs(delta);
    sum += v[i];
  }
  if (batch.size()) value_mean_.add(sum / static_cast<double>(batch.size()));
}

void ValueTdError::train(const Batch& batch, const Batch& rx_batch) {
  (void)rx_batch;
  compute_targets(batch);
  const int rows = static_cast<int>(batch.size());
  loss_.add(value_.fit(batch.obs_data(), target_.data(), rows));
  value_.soft_update(static_cast<float>(config_.tau));
}

void ValueTdError::report(Metrics& out) {
  out.add("value_loss", loss_.mean());
  out.add("value_mean", value_mean_.mean());
  loss_.reset();
  value_mean_.reset();
}

void ValueTdError::save(ArchiveWriter& out) const {
  value_.save(out, "value");
  loss_.save(out, "value_loss");
  value_mean_.save(out, "value_mean");
}

void ValueTdError::load(const ArchiveReader& in) {
  value_.load(in, "value");
  loss_.load(in, "value_loss");
  value_mean_.load(in, "value_mean");
}

}  // namespace xplore::qxplore
