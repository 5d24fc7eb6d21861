// SPDX-License-Identifier: MIT
// The SDK's EpisodeGuard: the protocol errors name the env and say what was wrong, the
// limit truncates, and its state goes through a checkpoint by name (and only into the
// env that saved it).
#include "xplore/episode_guard.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>
#include <vector>

namespace xplore {
namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const EnvUsageError& e) {
    return e.what();
  }
  return "";
}

TEST(EpisodeGuard, StepOutsideAnEpisodeSaysWhich) {
  EpisodeGuard g("test/Line-v0");
  const std::vector<float> action(2), obs(3);
  EXPECT_EQ(error_of([&] { g.check_step(action, 2, obs, 3); }), "test/Line-v0: step() called before reset()");
  g.begin();
  EXPECT_EQ(error_of([&] { g.check_step(action, 2, obs, 3); }), "");
  g.end_if(true);
  EXPECT_EQ(error_of([&] { g.check_step(action, 2, obs, 3); }),
            "test/Line-v0: step() called after the episode ended; call reset() first");
  EXPECT_EQ(error_of([&] { g.check_running("set_state()"); }), "test/Line-v0: set_state() needs a running episode");
}

TEST(EpisodeGuard, WrongSizesAndNonFiniteActionsAreNamed) {
  EpisodeGuard g("test/Line-v0");
  g.begin();
  const std::vector<float> action(2), obs(3);
  EXPECT_EQ(error_of([&] { g.check_step(action, 1, obs, 3); }),
            "test/Line-v0: action has the wrong size; expected 1 float(s), found 2");
  EXPECT_EQ(error_of([&] { g.check_step(action, 2, obs, 4); }),
            "test/Line-v0: observation buffer has the wrong size; expected 4 float(s), found 3");
  const std::vector<float> bad = {0.5f, std::nanf("")};
  EXPECT_EQ(error_of([&] { g.check_finite(bad); }), "test/Line-v0: action[1] is not finite");
  EXPECT_EQ(error_of([&] { g.check_finite(action); }), "");
}

TEST(EpisodeGuard, TheLimitTruncatesAndEndIfEnds) {
  EpisodeGuard g("test/Line-v0");
  g.begin();
  EXPECT_FALSE(g.count_step(3));
  EXPECT_FALSE(g.count_step(3));
  EXPECT_TRUE(g.count_step(3));
  EXPECT_EQ(g.steps(), 3);
  EXPECT_TRUE(g.running()) << "count_step alone does not end the episode";
  g.end_if(false);
  EXPECT_TRUE(g.running());
  g.end_if(true);
  EXPECT_FALSE(g.running());
  g.begin();
  EXPECT_EQ(g.steps(), 0);
}

TEST(EpisodeGuard, StateGoesThroughACheckpointByName) {
  EpisodeGuard g("test/Line-v0");
  g.begin();
  g.count_step(10);
  g.count_step(10);
  ArchiveWriter out;
  g.save(out);
  const ArchiveReader in = ArchiveReader::parse(out.serialize());
  EXPECT_EQ(in.get_u64("episode/steps"), 2u);
  EXPECT_EQ(in.get_string("episode/env"), "test/Line-v0");

  EpisodeGuard restored("test/Line-v0");
  restored.load(in);
  EXPECT_TRUE(restored.running());
  EXPECT_EQ(restored.steps(), 2);
  const std::vector<float> action(1), obs(1);
  EXPECT_EQ(error_of([&] { restored.check_step(action, 1, obs, 1); }), "");

  EpisodeGuard other("test/Other-v0");
  EXPECT_THROW(other.load(in), ArchiveError);
  EXPECT_FALSE(other.running());
}

}  // namespace
}  // namespace xplore
