// SPDX-License-Identifier: MIT
// Named scalars that components report at evaluation time (losses, bonus statistics).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "xplore/archive.h"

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

// The mean, population std and max of a scalar since the last reset: a loss, a bonus or
// any value averaged between two reports (every component's one kind of running average),
// saved in a checkpoint by name.
class RunningAverage {
 public:
  void add(double x);
  void add(std::span<const float> x);
  std::uint64_t count() const { return count_; }
  double sum() const { return sum_; }
  // 0 when empty
  double mean() const;
  // NaN when empty, for a value that is not there to report (a loss before any update)
  double mean_or_nan() const;
  double stddev() const;  // 0 when empty
  double max() const { return count_ ? max_ : 0.0; }
  void reset() { *this = RunningAverage{}; }

  // Writes the sums under "name/" (sum, sum_sq, max, count); load restores them.
  void save(ArchiveWriter& out, std::string_view name) const;
  void load(const ArchiveReader& in, std::string_view name);

 private:
  double sum_ = 0, sum_sq_ = 0, max_ = 0;
  std::uint64_t count_ = 0;
};

}  // namespace xplore
