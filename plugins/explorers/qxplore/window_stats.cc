// SPDX-License-Identifier: MIT
// WindowStats: running sums between reports.
#include "window_stats.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace xplore::qxplore {

void WindowStats::add(double x) {
  max_ = count_ ? std::max(max_, x) : x;
  sum_ += x;
  sum_sq_ += x * x;
  ++count_;
}

void WindowStats::add(const float* x, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) add(static_cast<double>(x[i]));
}

double WindowStats::mean() const { return count_ ? sum_ / static_cast<double>(count_) : 0.0; }

double WindowStats::stddev() const {
  if (!count_) return 0.0;
  const double m = mean();
  return std::sqrt(std::max(0.0, sum_sq_ / static_cast<double>(count_) - m * m));
}

void WindowStats::reset() { *this = WindowStats{}; }

void WindowStats::save(ArchiveWriter& out, std::string_view name) const {
  const std::string n(name);
  const double sums[3] = {sum_, sum_sq_, max_};
  out.put_doubles(n + "/sums", sums);
  out.put_u64(n + "/count", count_);
}

void WindowStats::load(const ArchiveReader& in, std::string_view name) {
  const std::string n(name);
  double sums[3];
  in.get_doubles(n + "/sums", sums);
  sum_ = sums[0];
  sum_sq_ = sums[1];
  max_ = sums[2];
  count_ = in.get_u64(n + "/count");
}

}  // namespace xplore::qxplore
