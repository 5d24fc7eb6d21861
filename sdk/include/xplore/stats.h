// SPDX-License-Identifier: MIT
// Running mean and standard deviation over vectors (Chan's parallel update).
#pragma once

#include <span>
#include <string_view>
#include <vector>

#include "xplore/archive.h"

namespace xplore {

class RunningMeanStd {
 public:
  RunningMeanStd() = default;
  explicit RunningMeanStd(std::size_t dim);

  // Adds `rows` samples of dim() values each (row-major): the batch's own mean and
  // squared deviations are combined with the running ones by Chan's parallel formula.
  void update(const float* x, std::size_t rows);
  void update(std::span<const float> one) { update(one.data(), 1); }

  std::size_t dim() const { return mean_.size(); }
  double count() const { return count_; }
  std::span<const double> mean() const { return mean_; }
  // Population variance per dimension (0 before two samples).
  std::span<const double> var() const { return var_; }
  double stddev(std::size_t i) const;

  // x <- clip((x - mean) / (std + eps), -clip, clip), in place; x holds whole rows.
  void normalize(std::span<float> x, float clip, float eps = 1e-8f) const;

  void save(ArchiveWriter& out, std::string_view name) const;
  void load(const ArchiveReader& in, std::string_view name);

 private:
  std::vector<double> mean_, var_;
  double count_ = 0;
  std::vector<double> batch_mean_, batch_m2_;  // update scratch, so a warm update allocates nothing
};

}  // namespace xplore
