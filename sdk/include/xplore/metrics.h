// SPDX-License-Identifier: MIT
// Named scalars that components report at evaluation time (losses, bonus statistics).
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace xplore {

// Collected once per evaluation, never per step; the kernel prefixes each name with the
// component that reported it ("learner/critic_loss").
class Metrics {
 public:
  void add(std::string name, double value) { values_.emplace_back(std::move(name), value); }
  const std::vector<std::pair<std::string, double>>& values() const { return values_; }
  void clear() { values_.clear(); }

 private:
  std::vector<std::pair<std::string, double>> values_;
};

// Mean of a scalar since the last reset; for losses averaged between reports.
class RunningAverage {
 public:
  void add(double x) { sum_ += x; ++count_; }
  double mean() const { return count_ ? sum_ / static_cast<double>(count_) : 0.0; }
  long count() const { return count_; }
  double sum() const { return sum_; }
  void reset() { sum_ = 0; count_ = 0; }
  // Puts back a saved sum and count (checkpoints).
  void restore(double sum, long count) { sum_ = sum; count_ = count; }

 private:
  double sum_ = 0;
  long count_ = 0;
};

}  // namespace xplore
