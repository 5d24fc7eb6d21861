// SPDX-License-Identifier: MIT
// Rng: a seed gives one stream, names and indices give independent ones, the state is the
// whole story, and draws peeked ahead are the draws that come.
#include <gtest/gtest.h>

#include <cstdint>
#include <stdexcept>
#include <vector>

#include "xplore/rng.h"

namespace xplore {
namespace {

std::vector<std::uint64_t> draws(Rng rng, int n) {
  std::vector<std::uint64_t> out(static_cast<std::size_t>(n));
  for (auto& x : out) x = rng.next_u64();
  return out;
}

TEST(Rng, ASeedGivesOneStreamAndNamesGiveOthers) {
  EXPECT_EQ(draws(Rng(3), 50), draws(Rng(3), 50));
  EXPECT_NE(draws(Rng(3), 50), draws(Rng(4), 50));
  const Rng root(3);
  EXPECT_EQ(draws(root.derive("q1"), 20), draws(root.derive("q1"), 20));
  EXPECT_NE(draws(root.derive("q1"), 20), draws(root.derive("q2"), 20));
  EXPECT_NE(draws(root.derive(std::uint64_t{1}), 20), draws(root.derive(std::uint64_t{2}), 20));
  EXPECT_NE(draws(root.derive("q1"), 20), draws(root, 20));
}

TEST(Rng, TheStateIsTheWholeStory) {
  Rng a(9);
  for (int i = 0; i < 7; ++i) a.next_u64();
  Rng b;
  b.set_state(a.state());
  EXPECT_EQ(a, b);
  EXPECT_EQ(draws(a, 30), draws(b, 30));
}

// CEM's noise threads fill blocks of one buffer from peeked draws and then discard them:
// the same numbers as drawing one at a time, and the stream goes on from the same place
TEST(Rng, PeekedDrawsAreTheDrawsThatComeAndDiscardSkipsThem) {
  Rng rng(5);
  rng.next_u64();
  const std::vector<std::uint64_t> expected = draws(rng, 100);
  std::vector<std::uint64_t> peeked(100);
  for (int i = 99; i >= 0; --i) peeked[static_cast<std::size_t>(i)] = rng.peek_u64(static_cast<std::uint64_t>(i));
  EXPECT_EQ(peeked, expected);
  Rng drawn = rng;
  for (int i = 0; i < 100; ++i) drawn.next_u64();
  rng.discard(100);
  EXPECT_EQ(rng, drawn);
  EXPECT_EQ(rng.next_u64(), drawn.next_u64());
}

TEST(Rng, UniformsStayInTheirRanges) {
  Rng rng(11);
  for (int i = 0; i < 10000; ++i) {
    const float u = rng.uniform();
    EXPECT_GE(u, 0.0f);
    EXPECT_LT(u, 1.0f);
    const float v = rng.uniform(-2.0f, 3.0f);
    EXPECT_GE(v, -2.0f);
    EXPECT_LT(v, 3.0f);
    const std::int64_t k = rng.integer(7);
    EXPECT_GE(k, 0);
    EXPECT_LT(k, 7);
  }
  EXPECT_THROW(rng.integer(0), std::invalid_argument);
}

}  // namespace
}  // namespace xplore
