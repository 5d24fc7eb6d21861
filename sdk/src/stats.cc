// SPDX-License-Identifier: MIT
// Running mean and variance per dimension, merged batch by batch (Chan et al.) in double.
#include "xplore/stats.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace xplore {

struct RunningMeanStd::Impl {
  std::vector<double> mean_, var_;
  double count_ = 0;
  std::vector<double> batch_mean_, batch_m2_;  // update scratch, so a warm update allocates nothing
};

RunningMeanStd::RunningMeanStd() = default;
XPLORE_PIMPL_MEMBERS_DEFAULT(RunningMeanStd);

RunningMeanStd::RunningMeanStd(std::size_t dim)
    : impl_(std::in_place, Impl{std::vector<double>(dim, 0.0), std::vector<double>(dim, 0.0), 0.0,
                                std::vector<double>(dim, 0.0), std::vector<double>(dim, 0.0)}) {}

std::size_t RunningMeanStd::dim() const { return impl_->mean_.size(); }
double RunningMeanStd::count() const { return impl_->count_; }
std::span<const double> RunningMeanStd::mean() const { return impl_->mean_; }
std::span<const double> RunningMeanStd::var() const { return impl_->var_; }

void RunningMeanStd::update(const float* x, std::size_t rows) {
  Impl& self = *impl_;
  if (rows == 0) return;
  const std::size_t d = dim();
  self.batch_mean_.resize(d);
  self.batch_m2_.resize(d);

  // the batch's mean, then its sum of squared deviations (two passes, both in double)
  std::fill(self.batch_mean_.begin(), self.batch_mean_.end(), 0.0);
  std::fill(self.batch_m2_.begin(), self.batch_m2_.end(), 0.0);
  for (std::size_t r = 0; r < rows; ++r)
    for (std::size_t i = 0; i < d; ++i) self.batch_mean_[i] += x[r * d + i];
  const double n_b = static_cast<double>(rows);
  for (std::size_t i = 0; i < d; ++i) self.batch_mean_[i] /= n_b;
  for (std::size_t r = 0; r < rows; ++r)
    for (std::size_t i = 0; i < d; ++i) {
      const double diff = x[r * d + i] - self.batch_mean_[i];
      self.batch_m2_[i] += diff * diff;
    }

  // merge: M2 = M2_a + M2_b + delta^2 n_a n_b / n
  const double n_a = self.count_;
  const double n = n_a + n_b;
  for (std::size_t i = 0; i < d; ++i) {
    const double delta = self.batch_mean_[i] - self.mean_[i];
    const double m2 = self.var_[i] * n_a + self.batch_m2_[i] + delta * delta * n_a * n_b / n;
    self.mean_[i] += delta * n_b / n;
    self.var_[i] = m2 / n;
  }
  self.count_ = n;
}

double RunningMeanStd::stddev(std::size_t i) const { return std::sqrt(impl_->var_[i]); }

void RunningMeanStd::normalize(std::span<float> x, float clip, float eps) const {
  const std::size_t d = dim();
  if (d == 0 || x.size() % d != 0)
    throw std::invalid_argument("RunningMeanStd::normalize: expected whole rows of " +
                                std::to_string(d) + " values, got " + std::to_string(x.size()));
  const double limit = clip;
  for (std::size_t row = 0; row < x.size(); row += d)
    for (std::size_t i = 0; i < d; ++i) {
      const double z = (x[row + i] - impl_->mean_[i]) / (std::sqrt(impl_->var_[i]) + eps);
      x[row + i] = static_cast<float>(std::clamp(z, -limit, limit));
    }
}

void RunningMeanStd::save(ArchiveWriter& out, std::string_view name) const {
  const Impl& d = *impl_;
  ArchiveWriter w = out.scope(name);
  w.put_f64("count", d.count_);
  w.put_doubles("mean", d.mean_);
  w.put_doubles("var", d.var_);
}

void RunningMeanStd::load(const ArchiveReader& in, std::string_view name) {
  Impl& d = *impl_;
  const ArchiveReader r = in.scope(name);
  r.get_doubles("mean", d.mean_);
  r.get_doubles("var", d.var_);
  d.count_ = r.get_f64("count");
}

}  // namespace xplore
