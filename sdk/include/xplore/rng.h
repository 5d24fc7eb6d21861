// SPDX-License-Identifier: MIT
// Seeded, counter-based random streams: cheap to derive by name and to save.
#pragma once

#include <cstdint>
#include <string_view>

namespace xplore {

namespace detail {
inline constexpr std::uint64_t kRngGolden = 0x9e3779b97f4a7c15ULL;
// SplitMix64's finaliser
inline std::uint64_t rng_mix(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}
}  // namespace detail

// A stream is a 64-bit key and a 64-bit counter; each draw hashes (key, counter) with
// SplitMix64's finaliser. Deriving by name gives independent streams, so adding a new
// consumer of randomness never shifts another's numbers. The whole state is two words.
class Rng {
 public:
  struct State {
    std::uint64_t key = 0;
    std::uint64_t counter = 0;
  };

  Rng() = default;
  // The root stream of a run.
  explicit Rng(std::uint64_t seed);
  // The stream named `name` under this one; this stream's counter is not touched.
  Rng derive(std::string_view name) const;
  // The stream numbered `index` under this one (for actors, episodes, seeds).
  Rng derive(std::uint64_t index) const;

  std::uint64_t next_u64();
  // What next_u64() would return `ahead` draws from now, without drawing: counter-based
  // draws can be taken in any order (threads filling parts of one buffer, say) and then
  // skipped with discard, with the same numbers as drawing them one by one.
  std::uint64_t peek_u64(std::uint64_t ahead) const {
    return detail::rng_mix(state_.key + detail::kRngGolden * (state_.counter + ahead + 1));
  }
  // Moves the stream on by n draws.
  void discard(std::uint64_t n) { state_.counter += n; }
  // Uniform in [0, 1).
  float uniform();
  // Uniform in [low, high).
  float uniform(float low, float high);
  // Standard normal (Box-Muller, one value per two draws, no cached spare).
  float normal();
  // Uniform integer in [0, n); n must be positive.
  std::int64_t integer(std::int64_t n);

  State state() const { return state_; }
  void set_state(State s) { state_ = s; }
  bool operator==(const Rng& other) const {
    return state_.key == other.state_.key && state_.counter == other.state_.counter;
  }

 private:
  State state_;
};

// FNV-1a of a string, used to turn names into stream keys.
std::uint64_t hash_name(std::string_view name);

}  // namespace xplore
