// SPDX-License-Identifier: MIT
// Mean, std and max of a scalar since the last report, in a form a checkpoint can hold.
#pragma once

#include <cstdint>
#include <string_view>

#include "xplore/archive.h"

namespace xplore::qxplore {

// Sums of a scalar between two reports.
class WindowStats {
 public:
  // Adds one value.
  void add(double x);
  // Adds `n` values.
  void add(const float* x, std::size_t n);
  // Values since the last reset.
  std::uint64_t count() const { return count_; }
  // The mean, population std and max since the last reset (0 when empty).
  double mean() const;
  double stddev() const;
  double max() const { return count_ ? max_ : 0.0; }
  // Forgets every value.
  void reset();

  // Writes the sums under "name/".
  void save(ArchiveWriter& out, std::string_view name) const;
  // Restores what save() wrote.
  void load(const ArchiveReader& in, std::string_view name);

 private:
  double sum_ = 0, sum_sq_ = 0, max_ = 0;
  std::uint64_t count_ = 0;
};

}  // namespace xplore::qxplore
