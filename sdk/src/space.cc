// SPDX-License-Identifier: MIT
// Box and Discrete spaces: construction, membership and description.
#include "xplore/space.h"

#include "xplore/env.h"
#include "xplore/rng.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace xplore {


Space Space::box(std::vector<float> low, std::vector<float> high) {
  if (low.size() != high.size())
    throw std::invalid_argument("Space::box: low has " + std::to_string(low.size()) + " values, high has " +
                                std::to_string(high.size()));
  Space s;
  s.kind_ = Kind::box;
  s.low_ = std::move(low);
  s.high_ = std::move(high);
  return s;
}

Space Space::box(std::size_t dim, float low, float high) {
  return box(std::vector<float>(dim, low), std::vector<float>(dim, high));
}

Space Space::discrete(std::int64_t n) {
  Space s;
  s.kind_ = Kind::discrete;
  s.n_ = n;
  return s;
}

bool Space::contains(std::span<const float> x) const {
  if (x.size() != dim()) return false;
  if (kind_ == Kind::discrete) {
    const float v = x[0];
    return std::isfinite(v) && v >= 0 && v < static_cast<float>(n_) && std::floor(v) == v;
  }
  for (std::size_t i = 0; i < x.size(); ++i)
    if (!(x[i] >= low_[i] && x[i] <= high_[i])) return false;  // NaN fails too
  return true;
}

void Space::sample(Rng& rng, std::span<float> x) const {
  if (kind_ == Kind::discrete) {
    x[0] = static_cast<float>(rng.integer(n_));
    return;
  }
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = rng.uniform(low_[i], high_[i]);
}

std::string Space::validate() const {
  if (kind_ == Kind::discrete) return n_ > 0 ? "" : "Discrete space needs n > 0, found " + std::to_string(n_);
  if (low_.empty()) return "Box space has no dimensions";
  for (std::size_t i = 0; i < low_.size(); ++i) {
    if (!std::isfinite(low_[i]) || !std::isfinite(high_[i]))
      return "Box bound " + std::to_string(i) + " is not finite (Xplore's boxes are bounded)";
    if (low_[i] > high_[i]) return "Box bound " + std::to_string(i) + " has low > high";
  }
  return "";
}

std::size_t Space::box_dim(std::string_view who, std::string_view what) const {
  if (!is_box())
    throw std::invalid_argument(std::string(who) + ": expected a Box " + std::string(what) + " space, got " + describe());
  return dim();
}

std::string Space::describe() const {
  std::ostringstream os;
  if (kind_ == Kind::discrete) {
    os << "Discrete(" << n_ << ")";
    return os.str();
  }
  bool uniform = true;
  for (std::size_t i = 1; i < low_.size(); ++i) uniform = uniform && low_[i] == low_[0] && high_[i] == high_[0];
  os << "Box(" << low_.size();
  if (uniform && !low_.empty()) os << ", [" << low_[0] << ", " << high_[0] << "]";
  os << ")";
  return os.str();
}

}  // namespace xplore
