// SPDX-License-Identifier: MIT
// Counter-based random streams (SplitMix64 finaliser over key + counter).
#include "xplore/rng.h"

#include <cmath>
#include <stdexcept>

namespace xplore {

using detail::kRngGolden;
using detail::rng_mix;

std::uint64_t hash_name(std::string_view name) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : name) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

Rng::Rng(std::uint64_t seed) { state_.key = rng_mix(seed + kRngGolden); }

Rng Rng::derive(std::string_view name) const {
  Rng r;
  r.state_.key = rng_mix(state_.key ^ rng_mix(hash_name(name)));
  return r;
}

Rng Rng::derive(std::uint64_t index) const {
  Rng r;
  r.state_.key = rng_mix(state_.key + rng_mix(index + 0x632be59bd9b4e019ULL));
  return r;
}

std::uint64_t Rng::next_u64() {
  const std::uint64_t x = peek_u64(0);
  ++state_.counter;
  return x;
}

float Rng::uniform() {
  // 24 random bits give every float in [0, 1) with spacing 2^-24.
  return static_cast<float>(next_u64() >> 40) * 0x1.0p-24f;
}

float Rng::uniform(float low, float high) { return low + (high - low) * uniform(); }

float Rng::normal() {
  // Box-Muller on two fresh 53-bit uniforms; u1 in (0, 1] keeps the log finite.
  const double u1 = (static_cast<double>(next_u64() >> 11) + 1.0) * 0x1.0p-53;
  const double u2 = static_cast<double>(next_u64() >> 11) * 0x1.0p-53;
  return static_cast<float>(std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2));
}

std::int64_t Rng::integer(std::int64_t n) {
  if (n <= 0) throw std::invalid_argument("Rng::integer: n must be positive");
  // Lemire's multiply-shift; the bias is below 2^-64 * n, negligible for our n.
  const unsigned __int128 product = static_cast<unsigned __int128>(next_u64()) * static_cast<std::uint64_t>(n);
  return static_cast<std::int64_t>(product >> 64);
}

}  // namespace xplore
