// SPDX-License-Identifier: MIT
// Running mean and variance per dimension, merged batch by batch (Chan et al.) in double.
#include "xplore/stats.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace xplore {

RunningMeanStd::RunningMeanStd(std::size_t dim)
    : mean_(dim, 0.0), var_(dim, 0.0), batch_mean_(dim, 0.0), batch_m2_(dim, 0.0) {}

void RunningMeanStd::update(const float* x, std::size_t rows) {
  if (rows == 0) return;
  const std::size_t d = dim();
  batch_mean_.resize(d);
  batch_m2_.resize(d);

  // the batch's mean, then its sum of squared deviations (two passes, both in double)
  std::fill(batch_mean_.begin(), batch_mean_.end(), 0.0);
  std::fill(batch_m2_.begin(), batch_m2_.end(), 0.0);
  for (std::size_t r = 0; r < rows; ++r)
    for (std::size_t i = 0; i < d; ++i) batch_mean_[i] += x[r * d + i];
  const double n_b = static_cast<double>(rows);
  for (std::size_t i = 0; i < d; ++i) batch_mean_[i] /= n_b;
  for (std::size_t r = 0; r < rows; ++r)
    for (std::size_t i = 0; i < d; ++i) {
      const double diff = x[r * d + i] - batch_mean_[i];
      batch_m2_[i] += diff * diff;
    }

  // merge: M2 = M2_a + M2_b + delta^2 n_a n_b / n
  const double n_a = count_;
  const double n = n_a + n_b;
  for (std::size_t i = 0; i < d; ++i) {
    const double delta = batch_mean_[i] - mean_[i];
    const double m2 = var_[i] * n_a + batch_m2_[i] + delta * delta * n_a * n_b / n;
    mean_[i] += delta * n_b / n;
    var_[i] = m2 / n;
  }
  count_ = n;
}

double RunningMeanStd::stddev(std::size_t i) const { return std::sqrt(var_[i]); }

void RunningMeanStd::normalize(std::span<float> x, float clip, float eps) const {
  const std::size_t d = dim();
  if (d == 0 || x.size() % d != 0)
    throw std::invalid_argument("RunningMeanStd::normalize: expected whole rows of " +
                                std::to_string(d) + " values, got " + std::to_string(x.size()));
  const double limit = clip;
  for (std::size_t row = 0; row < x.size(); row += d)
    for (std::size_t i = 0; i < d; ++i) {
      const double z = (x[row + i] - mean_[i]) / (std::sqrt(var_[i]) + eps);
      x[row + i] = static_cast<float>(std::clamp(z, -limit, limit));
    }
}

void RunningMeanStd::save(ArchiveWriter& out, std::string_view name) const {
  ArchiveWriter w = out.scope(name);
  w.put_f64("count", count_);
  w.put_doubles("mean", mean_);
  w.put_doubles("var", var_);
}

void RunningMeanStd::load(const ArchiveReader& in, std::string_view name) {
  const ArchiveReader r = in.scope(name);
  r.get_doubles("mean", mean_);
  r.get_doubles("var", var_);
  count_ = r.get_f64("count");
}

}  // namespace xplore
