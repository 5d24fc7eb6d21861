// SPDX-License-Identifier: MIT
// RunningAverage: a scalar's sums between two reports (xplore/metrics.h).
#include "xplore/metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace xplore {

void RunningAverage::add(double x) {
  max_ = count_ ? std::max(max_, x) : x;
  sum_ += x;
  sum_sq_ += x * x;
  ++count_;
}

void RunningAverage::add(std::span<const float> x) {
  for (const float v : x) add(static_cast<double>(v));
}

double RunningAverage::mean() const { return count_ ? sum_ / static_cast<double>(count_) : 0.0; }

double RunningAverage::mean_or_nan() const { return count_ ? mean() : std::numeric_limits<double>::quiet_NaN(); }

double RunningAverage::stddev() const {
  if (!count_) return 0.0;
  const double m = mean();
  return std::sqrt(std::max(0.0, sum_sq_ / static_cast<double>(count_) - m * m));
}

void RunningAverage::save(ArchiveWriter& out, std::string_view name) const {
  ArchiveWriter w = out.scope(name);
  w.put_f64("sum", sum_);
  w.put_f64("sum_sq", sum_sq_);
  w.put_f64("max", max_);
  w.put_u64("count", count_);
}

void RunningAverage::load(const ArchiveReader& in, std::string_view name) {
  const ArchiveReader r = in.scope(name);
  sum_ = r.get_f64("sum");
  sum_sq_ = r.get_f64("sum_sq");
  max_ = r.get_f64("max");
  count_ = r.get_u64("count");
}

}  // namespace xplore
