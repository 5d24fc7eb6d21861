// SPDX-License-Identifier: MIT
// Running mean and standard deviation over vectors (Chan's parallel update).
#pragma once

#include <span>
#include <string_view>
#include <vector>

#include "xplore/archive.h"
#include "xplore/pimpl.h"

namespace xplore {

class RunningMeanStd {
 public:
  RunningMeanStd();
  XPLORE_PIMPL_MEMBERS(RunningMeanStd);
  explicit RunningMeanStd(std::size_t dim);

  // Adds `rows` samples of dim() values each (row-major): the batch's own mean and
  // squared deviations are combined with the running ones by Chan's parallel formula.
  void update(const float* x, std::size_t rows);
  void update(std::span<const float> one) { update(one.data(), 1); }

  std::size_t dim() const;
  double count() const;
  std::span<const double> mean() const;
  // Population variance per dimension (0 before two samples).
  std::span<const double> var() const;
  double stddev(std::size_t i) const;

  // x <- clip((x - mean) / (std + eps), -clip, clip), in place; x holds whole rows.
  void normalize(std::span<float> x, float clip, float eps = 1e-8f) const;

  void save(ArchiveWriter& out, std::string_view name) const;
  void load(const ArchiveReader& in, std::string_view name);

 private:
  struct Impl;  // the running moments and the update's scratch (src/stats.cc)
  Pimpl<Impl> impl_;
};

}  // namespace xplore
