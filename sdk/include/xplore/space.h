// SPDX-License-Identifier: MIT
// Observation and action spaces: bounded boxes of float32 and discrete sets.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace xplore {

class Rng;

// A space is either a Box (a bounded float vector) or Discrete (n choices). A discrete
// value travels as one float holding the index, so every buffer in Xplore is float.
class Space {
 public:
  enum class Kind { box, discrete };

  // A box with per-dimension bounds; low and high must have the same size.
  static Space box(std::vector<float> low, std::vector<float> high);
  // A box of `dim` dimensions, each in [low, high].
  static Space box(std::size_t dim, float low, float high);
  // A discrete space of n choices, 0 .. n-1.
  static Space discrete(std::int64_t n);

  Space() = default;

  Kind kind() const { return kind_; }
  bool is_box() const { return kind_ == Kind::box; }
  bool is_discrete() const { return kind_ == Kind::discrete; }
  // Number of floats a value of this space occupies (1 for Discrete).
  std::size_t dim() const { return kind_ == Kind::box ? low_.size() : 1; }
  // Number of choices of a Discrete space (0 for a Box).
  std::int64_t n() const { return n_; }
  const std::vector<float>& low() const { return low_; }
  const std::vector<float>& high() const { return high_; }

  // True when x has the right size and lies inside the bounds (an integer index < n).
  bool contains(std::span<const float> x) const;
  // Writes a uniformly drawn value of this space into x (dim() floats): each Box
  // dimension uniform in [low, high), a Discrete index uniform in [0, n).
  void sample(Rng& rng, std::span<float> x) const;
  // Empty when the space is well formed, else what is wrong with it.
  std::string validate() const;
  // Human-readable form, e.g. "Box(3, [-1, 1])" or "Discrete(6)".
  std::string describe() const;
  // dim() of a Box; for another kind throws std::invalid_argument("<who>: expected a Box
  // <what> space, got Discrete(6)"), for a component that reads floats ("rnd-v1", "observation").
  std::size_t box_dim(std::string_view who, std::string_view what) const;

 private:
  Kind kind_ = Kind::box;
  std::vector<float> low_, high_;
  std::int64_t n_ = 0;
};

}  // namespace xplore
