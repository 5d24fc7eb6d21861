// SPDX-License-Identifier: MIT
// Unit tests of the MinAtar games: scripted rule checks per game, seeding, sticky actions,
// save/load, rendering, registration, and the return of a uniformly random policy.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <set>
#include <string>
#include <variant>
#include <vector>

#include "envs/minatar/asterix.h"
#include "envs/minatar/breakout.h"
#include "envs/minatar/freeway.h"
#include "envs/minatar/game_env.h"
#include "envs/minatar/seaquest.h"
#include "envs/minatar/space_invaders.h"
#include "xplore/params.h"
#include "xplore/plugin.h"

extern "C" const xplore::PluginDescriptor* xplore_plugin_descriptor();

namespace xplore::minatar {
namespace {

const std::vector<std::string> kIds = {"minatar/Breakout-v0", "minatar/Freeway-v0", "minatar/Asterix-v0",
                                       "minatar/Seaquest-v0", "minatar/SpaceInvaders-v0"};

const ComponentEntry& entry(const std::string& id) {
  for (const ComponentEntry& e : xplore_plugin_descriptor()->components()->entries())
    if (e.id == id) return e;
  throw std::runtime_error("no component " + id);
}

// An env made through the plugin's registry, as the kernel makes it.
std::unique_ptr<GameEnv> make(const std::string& id, Params given = {}) {
  const ComponentEntry& e = entry(id);
  std::unique_ptr<Env> env = e.make_env(apply_schema(e.schema, given), EnvContext{"test"});
  auto* game_env = dynamic_cast<GameEnv*>(env.get());
  if (!game_env) throw std::runtime_error(id + " is not a GameEnv");
  env.release();
  return std::unique_ptr<GameEnv>(game_env);
}

// An env without sticky actions, so scripted actions are played as given.
std::unique_ptr<GameEnv> make_exact(const std::string& id) {
  Params p;
  p.set("sticky_action_prob", 0.0);
  return make(id, p);
}

StepResult act(Env& env, int a, std::vector<float>& obs) {
  const float action[1] = {static_cast<float>(a)};
  return env.step(action, obs);
}

float obs_at(const std::vector<float>& obs, int channels, int row, int col, int channel) {
  return obs[(static_cast<std::size_t>(row) * kSize + col) * channels + channel];
}

float channel_sum(const std::vector<float>& obs, int channels, int channel) {
  float s = 0;
  for (std::size_t i = channel; i < obs.size(); i += channels) s += obs[i];
  return s;
}

// ---- Breakout ----

class MinAtarBreakoutRules : public ::testing::Test {
 protected:
  void SetUp() override { game.reset(rng); }
  Breakout::State& s() { return game.state(); }
  Breakout game;
  Rng rng{0};
};

TEST(MinAtarBreakout, StartsWithThreeRowsOfBricksAndTheBallAtASideWall) {
  auto env = make("minatar/Breakout-v0");
  std::vector<float> obs(env->spec().observation.dim());
  std::set<int> starts;
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    env->reset(seed, obs);
    const auto& s = dynamic_cast<Breakout&>(env->game()).state();
    ASSERT_EQ(s.ball_y, 3);
    ASSERT_TRUE(s.ball_x == 0 || s.ball_x == 9);
    ASSERT_EQ(s.ball_dir, s.ball_x == 0 ? Breakout::down_right : Breakout::down_left);
    ASSERT_EQ(s.paddle_x, 4);
    ASSERT_EQ(s.bricks_left(), 30);
    starts.insert(s.ball_x);
    // the observation: bricks on rows 1-3, the paddle at (9, 4), one ball with its trail on it
    for (int row = 0; row < kSize; ++row)
      for (int col = 0; col < kSize; ++col)
        ASSERT_EQ(obs_at(obs, 4, row, col, Breakout::brick), row >= 1 && row <= 3 ? 1.0f : 0.0f);
    ASSERT_EQ(obs_at(obs, 4, 9, 4, Breakout::paddle), 1.0f);
    ASSERT_EQ(channel_sum(obs, 4, Breakout::paddle), 1.0f);
    ASSERT_EQ(obs_at(obs, 4, 3, s.ball_x, Breakout::ball), 1.0f);
    ASSERT_EQ(obs_at(obs, 4, 3, s.ball_x, Breakout::trail), 1.0f);
  }
  EXPECT_EQ(starts, (std::set<int>{0, 9}));  // both sides occur
}

TEST_F(MinAtarBreakoutRules, BallBouncesOffASideWall) {
  s().ball_x = 9;
  s().ball_y = 5;
  s().ball_dir = Breakout::down_right;
  const Outcome o = game.step(noop, rng);
  EXPECT_EQ(o.reward, 0);
  EXPECT_FALSE(o.terminal);
  EXPECT_EQ(s().ball_x, 9);
  EXPECT_EQ(s().ball_y, 6);
  EXPECT_EQ(s().ball_dir, Breakout::down_left);
  game.step(noop, rng);
  EXPECT_EQ(s().ball_x, 8);
  EXPECT_EQ(s().ball_y, 7);
}

TEST_F(MinAtarBreakoutRules, BallBouncesOffTheCeilingAndOutOfACorner) {
  s().bricks.fill(0);
  s().ball_x = 5;
  s().ball_y = 0;
  s().ball_dir = Breakout::up_left;
  game.step(noop, rng);
  EXPECT_EQ(s().ball_x, 4);
  EXPECT_EQ(s().ball_y, 0);
  EXPECT_EQ(s().ball_dir, Breakout::down_left);
  // a corner reflects both ways
  s().ball_x = 0;
  s().ball_y = 0;
  s().ball_dir = Breakout::up_left;
  game.step(noop, rng);
  EXPECT_EQ(s().ball_x, 0);
  EXPECT_EQ(s().ball_y, 0);
  EXPECT_EQ(s().ball_dir, Breakout::down_right);
}

TEST_F(MinAtarBreakoutRules, BreakingABrickGivesOneAndReflectsTheBall) {
  s().ball_x = 5;
  s().ball_y = 4;
  s().ball_dir = Breakout::up_right;
  const Outcome o = game.step(noop, rng);
  EXPECT_EQ(o.reward, 1);
  EXPECT_FALSE(s().brick_at(3, 6));
  EXPECT_EQ(s().bricks_left(), 29);
  EXPECT_EQ(s().ball_x, 6);
  EXPECT_EQ(s().ball_y, 4);  // stays below the wall
  EXPECT_EQ(s().ball_dir, Breakout::down_right);
  // no brick on the next cell: nothing more
  EXPECT_EQ(game.step(noop, rng).reward, 0);
}

TEST_F(MinAtarBreakoutRules, PaddleBouncesTheBallUpOrBackFromItsEdge) {
  s().ball_x = 3;
  s().ball_y = 8;
  s().ball_dir = Breakout::down_right;
  s().paddle_x = 3;  // under the ball: straight back up
  Outcome o = game.step(noop, rng);
  EXPECT_FALSE(o.terminal);
  EXPECT_EQ(s().ball_x, 4);
  EXPECT_EQ(s().ball_y, 8);
  EXPECT_EQ(s().ball_dir, Breakout::up_right);

  s().ball_x = 3;
  s().ball_y = 8;
  s().ball_dir = Breakout::down_right;
  s().paddle_x = 4;  // where the ball lands: back the way it came
  o = game.step(noop, rng);
  EXPECT_FALSE(o.terminal);
  EXPECT_EQ(s().ball_x, 4);
  EXPECT_EQ(s().ball_y, 8);
  EXPECT_EQ(s().ball_dir, Breakout::up_left);
}

TEST_F(MinAtarBreakoutRules, PaddleMovesFirstAndStopsAtTheWalls) {
  s().ball_x = 3;
  s().ball_y = 8;
  s().ball_dir = Breakout::down_right;
  s().paddle_x = 5;
  EXPECT_FALSE(game.step(left, rng).terminal);  // the paddle reaches 4 in time
  EXPECT_EQ(s().paddle_x, 4);
  // keep the ball in the air while the paddle moves about
  auto play = [&](Action a) {
    s().ball_x = 5;
    s().ball_y = 6;
    s().ball_dir = Breakout::up_left;
    EXPECT_FALSE(game.step(a, rng).terminal);
  };
  for (int i = 0; i < 12; ++i) play(right);
  EXPECT_EQ(s().paddle_x, 9);
  for (int i = 0; i < 12; ++i) play(left);
  EXPECT_EQ(s().paddle_x, 0);
  for (Action a : {noop, up, down, fire}) {
    play(a);
    EXPECT_EQ(s().paddle_x, 0);
  }
}

TEST(MinAtarBreakout, MissingTheBallEndsTheEpisode) {
  auto env = make_exact("minatar/Breakout-v0");
  std::vector<float> obs(env->spec().observation.dim());
  env->reset(1, obs);
  auto& s = dynamic_cast<Breakout&>(env->game()).state();
  s.ball_x = 3;
  s.ball_y = 8;
  s.ball_dir = Breakout::down_right;
  s.paddle_x = 7;
  const StepResult r = act(*env, noop, obs);
  EXPECT_TRUE(r.terminated);
  EXPECT_FALSE(r.truncated);
  EXPECT_EQ(r.reward, 0.0f);
  EXPECT_TRUE(std::isnan(r.is_success));
  EXPECT_EQ(obs_at(obs, 4, 9, 4, Breakout::ball), 1.0f);  // the ball lies on the bottom row
  EXPECT_THROW(act(*env, noop, obs), EnvUsageError);
}

TEST_F(MinAtarBreakoutRules, AMissedBallStaysDown) {
  s().ball_x = 3;
  s().ball_y = 8;
  s().ball_dir = Breakout::down_right;
  s().paddle_x = 7;
  EXPECT_TRUE(game.step(noop, rng).terminal);
  EXPECT_TRUE(game.step(right, rng).terminal);  // MinAtar's finished game ignores further frames
  EXPECT_EQ(s().ball_y, 9);
  EXPECT_EQ(s().paddle_x, 7);
}

TEST_F(MinAtarBreakoutRules, AClearedWallIsRefilledWhenTheBallReachesTheBottom) {
  s().bricks.fill(0);
  s().set_brick(2, 0, true);  // one brick left: no refill
  s().ball_x = 3;
  s().ball_y = 8;
  s().ball_dir = Breakout::down_right;
  s().paddle_x = 3;
  game.step(noop, rng);
  EXPECT_EQ(s().bricks_left(), 1);

  s().bricks.fill(0);
  s().ball_x = 3;
  s().ball_y = 8;
  s().ball_dir = Breakout::down_right;
  game.step(noop, rng);
  EXPECT_EQ(s().bricks_left(), 30);
  for (int col = 0; col < kSize; ++col) EXPECT_TRUE(s().brick_at(1, col) && s().brick_at(3, col));
}

// ---- Freeway ----

class MinAtarFreewayRules : public ::testing::Test {
 protected:
  void SetUp() override {
    game.reset(rng);
    // slow cars parked at column 0, far from the chicken's column 4
    for (auto& c : s().cars) {
      c.x = 0;
      c.speed = 5;
      c.timer = 5;
    }
  }
  Freeway::State& s() { return game.state(); }
  Freeway game;
  Rng rng{0};
};

TEST(MinAtarFreeway, StartsAtTheBottomWithACarInEveryLane) {
  auto env = make("minatar/Freeway-v0");
  std::vector<float> obs(env->spec().observation.dim());
  std::set<int> speeds;
  for (std::uint64_t seed = 0; seed < 10; ++seed) {
    env->reset(seed, obs);
    const auto& s = dynamic_cast<Freeway&>(env->game()).state();
    EXPECT_EQ(s.chicken_y, 9);
    EXPECT_EQ(obs_at(obs, 7, 9, 4, Freeway::chicken), 1.0f);
    for (int i = 0; i < Freeway::kCars; ++i) {
      const auto& c = s.cars[i];
      EXPECT_EQ(c.row, i + 1);
      EXPECT_EQ(c.x, 0);
      ASSERT_GE(std::abs(c.speed), 1);
      ASSERT_LE(std::abs(c.speed), 5);
      speeds.insert(c.speed);
      EXPECT_EQ(obs_at(obs, 7, c.row, 0, Freeway::car), 1.0f);
      // the trail is behind the car (wrapping), in the channel of its speed
      const int back = c.speed > 0 ? 9 : 1;
      EXPECT_EQ(obs_at(obs, 7, c.row, back, Freeway::speed1 + std::abs(c.speed) - 1), 1.0f);
    }
  }
  EXPECT_EQ(speeds.size(), 10u);  // every speed in both directions
}

TEST_F(MinAtarFreewayRules, ReachingTheTopGivesOneAndReturnsTheChickenToTheBottom) {
  s().chicken_y = 1;
  s().move_timer = 0;
  const Outcome o = game.step(up, rng);
  EXPECT_EQ(o.reward, 1);
  EXPECT_FALSE(o.terminal);
  EXPECT_EQ(s().chicken_y, 9);
  // the cars keep their places but get new speeds
  for (const auto& c : s().cars) {
    EXPECT_EQ(c.x, 0);
    EXPECT_EQ(c.timer, std::abs(c.speed) - 1);  // and count down on the same frame
  }
}

TEST_F(MinAtarFreewayRules, TheChickenMovesAtMostEveryThreeFrames) {
  std::vector<int> rows;
  for (int t = 0; t < 10; ++t) {
    game.step(up, rng);
    rows.push_back(s().chicken_y);
  }
  EXPECT_EQ(rows, (std::vector<int>{9, 9, 9, 8, 8, 8, 7, 7, 7, 6}));
  game.step(down, rng);
  game.step(down, rng);
  EXPECT_EQ(s().chicken_y, 6);
  game.step(down, rng);
  EXPECT_EQ(s().chicken_y, 7);
}

TEST_F(MinAtarFreewayRules, ACarHitPushesTheChickenBackToTheBottom) {
  // a car drives onto the chicken
  s().chicken_y = 5;
  auto& car = s().cars[4];  // lane 5
  car.x = 3;
  car.speed = 2;
  car.timer = 0;
  game.step(noop, rng);
  EXPECT_EQ(car.x, 4);
  EXPECT_EQ(s().chicken_y, 9);
  // the chicken walks into a car standing in its column
  s().chicken_y = 6;
  s().move_timer = 0;
  car.timer = 3;
  const Outcome o = game.step(up, rng);
  EXPECT_EQ(o.reward, 0);
  EXPECT_EQ(s().chicken_y, 9);
}

TEST_F(MinAtarFreewayRules, CarsWrapAroundTheScreen) {
  s().cars[0].x = 9;
  s().cars[0].speed = 1;
  s().cars[0].timer = 0;
  s().cars[1].x = 0;
  s().cars[1].speed = -1;
  s().cars[1].timer = 0;
  game.step(noop, rng);
  EXPECT_EQ(s().cars[0].x, 0);
  EXPECT_EQ(s().cars[1].x, 9);
  // a speed-1 car moves every second frame
  game.step(noop, rng);
  EXPECT_EQ(s().cars[0].x, 0);
  game.step(noop, rng);
  EXPECT_EQ(s().cars[0].x, 1);
}

TEST(MinAtarFreeway, EndsAfterTheTimeLimit) {
  auto env = make_exact("minatar/Freeway-v0");
  std::vector<float> obs(env->spec().observation.dim());
  env->reset(3, obs);
  StepResult r;
  int t = 0;
  do {
    r = act(*env, noop, obs);
    ++t;
  } while (!r.terminated && !r.truncated);
  EXPECT_TRUE(r.terminated);
  EXPECT_FALSE(r.truncated);
  EXPECT_EQ(t, Freeway::kTimeLimit + 1);  // MinAtar's timer ends the game on frame 2501
}

// ---- Asterix ----

class MinAtarAsterixRules : public ::testing::Test {
 protected:
  void SetUp() override { game.reset(rng); }
  Asterix::State& s() { return game.state(); }
  void place(int row, int x, bool rightwards, bool gold) {
    auto& e = s().entities[row - 1];
    e = {true, x, rightwards, gold};
  }
  Asterix game{true};
  Rng rng{0};
};

TEST_F(MinAtarAsterixRules, CollectingGoldGivesOne) {
  // the player steps onto gold
  place(5, 6, false, true);
  s().move_timer = 3;
  Outcome o = game.step(right, rng);
  EXPECT_EQ(o.reward, 1);
  EXPECT_FALSE(o.terminal);
  EXPECT_FALSE(s().entities[4].alive);
  // gold moves onto the player
  place(5, 7, false, true);
  s().move_timer = 0;
  o = game.step(noop, rng);
  EXPECT_EQ(o.reward, 1);
  EXPECT_FALSE(s().entities[4].alive);
}

TEST_F(MinAtarAsterixRules, TouchingAnEnemyEndsTheGame) {
  place(5, 6, false, false);
  s().move_timer = 3;
  EXPECT_TRUE(game.step(right, rng).terminal);
  // and an enemy that moves onto the player
  auto env = make_exact("minatar/Asterix-v0");
  std::vector<float> obs(env->spec().observation.dim());
  env->reset(0, obs);
  auto& es = dynamic_cast<Asterix&>(env->game()).state();
  es.entities[4] = {true, 4, true, false};
  es.move_timer = 0;
  const StepResult r = act(*env, noop, obs);
  EXPECT_TRUE(r.terminated);
  EXPECT_EQ(r.reward, 0.0f);
}

TEST_F(MinAtarAsterixRules, ThePlayerStaysBetweenRowsOneAndEight) {
  for (int i = 0; i < 10; ++i) game.step(up, rng);
  EXPECT_EQ(s().player_y, 1);
  for (int i = 0; i < 10; ++i) game.step(down, rng);
  EXPECT_EQ(s().player_y, 8);
  for (int i = 0; i < 10; ++i) game.step(left, rng);
  EXPECT_EQ(s().player_x, 0);
}

TEST_F(MinAtarAsterixRules, EntitiesSpawnAtTheSidesAndLeaveAtTheOtherSide) {
  for (int t = 0; t < 10; ++t) game.step(noop, rng);
  int alive = 0;
  for (const auto& e : s().entities) alive += e.alive;
  EXPECT_EQ(alive, 0);
  game.step(noop, rng);  // frame 11: the first spawn
  for (int i = 0; i < Asterix::kSlots; ++i) {
    const auto& e = s().entities[i];
    if (!e.alive) continue;
    ++alive;
    EXPECT_EQ(e.x, e.rightwards ? 1 : 8);  // spawned at a side, and moved on the same frame
  }
  EXPECT_EQ(alive, 1);

  s().entities.fill({});
  place(2, 9, true, false);
  s().move_timer = 0;
  game.step(noop, rng);
  EXPECT_FALSE(s().entities[1].alive);
}

TEST(MinAtarAsterix, DifficultyRampsEveryHundredOrSoFrames) {
  Rng rng(0);
  Asterix ramped(true), flat(false);
  ramped.reset(rng);
  flat.reset(rng);
  for (int t = 0; t < 101; ++t) ramped.step(noop, rng);
  EXPECT_EQ(ramped.state().spawn_speed, 10);
  ramped.step(noop, rng);
  EXPECT_EQ(ramped.state().spawn_speed, 9);  // spawns come faster
  EXPECT_EQ(ramped.state().move_speed, 5);
  EXPECT_EQ(ramped.state().ramp_index, 1);
  for (int t = 0; t < 102; ++t) ramped.step(noop, rng);
  EXPECT_EQ(ramped.state().spawn_speed, 8);
  EXPECT_EQ(ramped.state().move_speed, 4);  // every second ramp, moves come faster too
  for (int t = 0; t < 500; ++t) flat.step(noop, rng);
  EXPECT_EQ(flat.state().spawn_speed, 10);
  EXPECT_EQ(flat.state().move_speed, 5);
}

TEST(MinAtarAsterix, ObservationShowsEntitiesAndTheirTrails) {
  auto env = make_exact("minatar/Asterix-v0");
  std::vector<float> obs(env->spec().observation.dim());
  env->reset(0, obs);
  auto& s = dynamic_cast<Asterix&>(env->game()).state();
  s.entities[1] = {true, 3, true, true};    // gold on row 2 heading right
  s.entities[6] = {true, 6, false, false};  // an enemy on row 7 heading left
  s.move_timer = 4;
  s.player_x = 0;
  act(*env, noop, obs);
  EXPECT_EQ(obs_at(obs, 4, 2, 3, Asterix::gold), 1.0f);
  EXPECT_EQ(obs_at(obs, 4, 2, 2, Asterix::trail), 1.0f);
  EXPECT_EQ(obs_at(obs, 4, 7, 6, Asterix::enemy), 1.0f);
  EXPECT_EQ(obs_at(obs, 4, 7, 7, Asterix::trail), 1.0f);
  EXPECT_EQ(obs_at(obs, 4, 5, 0, Asterix::player), 1.0f);
  EXPECT_EQ(channel_sum(obs, 4, Asterix::trail), 2.0f);
}

// ---- Seaquest ----

class MinAtarSeaquestRules : public ::testing::Test {
 protected:
  void SetUp() override {
    game.reset(rng);
    s().sub_x = 5;
    s().sub_y = 4;
    s().surfaced = false;
  }
  Seaquest::State& s() { return game.state(); }
  static Seaquest::Mover mover(int x, int y, bool rightwards, int move_timer, int shot_timer = 0) {
    return {x, y, rightwards, move_timer, shot_timer};
  }
  Seaquest game{true};
  Rng rng{0};
};

TEST_F(MinAtarSeaquestRules, ShootingAFishOrASubGivesOne) {
  s().facing_right = true;
  s().fish.push_back(mover(7, 4, false, 3));
  Outcome o = game.step(fire, rng);
  EXPECT_EQ(o.reward, 0);
  ASSERT_EQ(s().friendly_bullets.size(), 1u);
  EXPECT_EQ(s().friendly_bullets[0].x, 6);  // fired from the front and flown one cell
  o = game.step(noop, rng);
  EXPECT_EQ(o.reward, 1);
  EXPECT_FALSE(o.terminal);
  EXPECT_TRUE(s().fish.empty());
  EXPECT_TRUE(s().friendly_bullets.empty());

  // an enemy sub facing away, shot from behind as the sub turns left
  s().subs.push_back(mover(3, 4, false, 3, 5));
  game.step(left, rng);  // turns (and moves to 4)
  while (s().shot_timer > 0) game.step(noop, rng);
  s().subs[0].x = 2;
  s().subs[0].move_timer = 3;
  o = game.step(fire, rng);  // the bullet flies to 3; the sub is at 2
  EXPECT_EQ(o.reward, 0);
  o = game.step(noop, rng);
  EXPECT_EQ(o.reward, 1);
  EXPECT_TRUE(s().subs.empty());
}

TEST_F(MinAtarSeaquestRules, AFishOnTheSubEndsTheGame) {
  s().fish.push_back(mover(6, 4, false, 0));
  const Outcome o = game.step(noop, rng);
  EXPECT_TRUE(o.terminal);
  EXPECT_EQ(o.reward, 0);
}

TEST_F(MinAtarSeaquestRules, AnEnemySubShootsAndItsBulletEndsTheGame) {
  s().subs.push_back(mover(8, 4, false, 3, 0));
  Outcome o = game.step(noop, rng);
  ASSERT_EQ(s().enemy_bullets.size(), 1u);
  EXPECT_EQ(s().enemy_bullets[0].x, 7);
  EXPECT_FALSE(o.terminal);
  EXPECT_FALSE(game.step(noop, rng).terminal);  // bullet at 6
  EXPECT_TRUE(game.step(noop, rng).terminal);   // bullet at 5: the sub
}

TEST_F(MinAtarSeaquestRules, DiversArePickedUpAndShownOnTheGauge) {
  s().divers.push_back(mover(6, 4, false, 0));
  game.step(noop, rng);
  EXPECT_TRUE(s().divers.empty());
  EXPECT_EQ(s().divers_held, 1);
  s().divers_held = 3;
  s().oxygen = 95;
  Grid grid(Seaquest::kChannels);
  game.draw(grid);
  for (int col = 0; col < kSize; ++col) {
    EXPECT_EQ(grid.at(9, col, Seaquest::diver_gauge), col >= 6 && col <= 8) << col;
    EXPECT_EQ(grid.at(9, col, Seaquest::oxygen_gauge), col < 4) << col;  // 95 * 10 / 200 = 4 cells
  }
  // no more than six divers on board
  s().divers_held = 6;
  s().divers.push_back(mover(5, 4, true, 3));
  game.step(noop, rng);
  EXPECT_EQ(s().divers_held, 6);
  EXPECT_EQ(s().divers.size(), 1u);
}

TEST_F(MinAtarSeaquestRules, SurfacingWithoutADiverEndsTheGame) {
  s().sub_y = 1;
  EXPECT_TRUE(game.step(up, rng).terminal);
}

TEST_F(MinAtarSeaquestRules, SurfacingWithDiversRefillsOxygenAndRamps) {
  s().sub_y = 1;
  s().divers_held = 2;
  s().oxygen = 50;
  Outcome o = game.step(up, rng);
  EXPECT_FALSE(o.terminal);
  EXPECT_EQ(o.reward, 0);
  EXPECT_EQ(s().divers_held, 1);  // one diver leaves
  EXPECT_EQ(s().oxygen, Seaquest::kMaxOxygen);
  EXPECT_EQ(s().ramp_index, 1);
  EXPECT_EQ(s().enemy_spawn_speed, Seaquest::kInitSpawnSpeed - 1);
  // staying at the surface changes nothing more
  o = game.step(noop, rng);
  EXPECT_FALSE(o.terminal);
  EXPECT_EQ(s().divers_held, 1);

  // six divers: all leave, and the oxygen left pays a point per tenth
  s().sub_y = 1;
  s().surfaced = false;
  s().divers_held = 6;
  s().oxygen = 150;
  o = game.step(up, rng);
  EXPECT_EQ(o.reward, 7);
  EXPECT_EQ(s().divers_held, 0);
  EXPECT_EQ(s().oxygen, Seaquest::kMaxOxygen);

  // without the ramp, surfacing leaves the speeds alone
  Seaquest flat(false);
  flat.reset(rng);
  flat.state().sub_y = 1;
  flat.state().surfaced = false;
  flat.state().divers_held = 1;
  flat.step(up, rng);
  EXPECT_EQ(flat.state().ramp_index, 0);
  EXPECT_EQ(flat.state().enemy_spawn_speed, Seaquest::kInitSpawnSpeed);
}

TEST_F(MinAtarSeaquestRules, RunningOutOfOxygenEndsTheGame) {
  s().oxygen = 1;
  EXPECT_FALSE(game.step(noop, rng).terminal);
  EXPECT_EQ(s().oxygen, 0);
  EXPECT_TRUE(game.step(noop, rng).terminal);
}

TEST(MinAtarSeaquest, DivingFromTheStartRunsOutOfAirAfterTwoHundredFrames) {
  Rng rng(5);
  Seaquest game(true);
  game.reset(rng);
  int t = 0;
  Outcome o;
  do {
    o = game.step(t == 0 ? down : noop, rng);
    ++t;
    // keep the sea empty so only the air can end the game
    game.state().fish.clear();
    game.state().subs.clear();
    game.state().enemy_bullets.clear();
  } while (!o.terminal && t < 1000);
  EXPECT_EQ(t, Seaquest::kMaxOxygen + 1);
}

// ---- Space Invaders ----

class MinAtarSpaceInvadersRules : public ::testing::Test {
 protected:
  void SetUp() override { game.reset(rng); }
  SpaceInvaders::State& s() { return game.state(); }
  void only_alien(int row, int col) {
    s().aliens.fill(0);
    SpaceInvaders::State::set(s().aliens, row, col, true);
  }
  SpaceInvaders game{true};
  Rng rng{0};
};

TEST_F(MinAtarSpaceInvadersRules, ShootingAnAlienGivesOne) {
  std::vector<int> rewards;
  for (int t = 0; t < 6; ++t) rewards.push_back(game.step(t == 0 ? fire : noop, rng).reward);
  EXPECT_EQ(rewards, (std::vector<int>{0, 0, 0, 0, 0, 1}));  // the bullet climbs from row 8 to row 3
  EXPECT_FALSE(SpaceInvaders::State::at(s().aliens, 3, 5));
  EXPECT_EQ(s().aliens_left(), 23);
}

TEST_F(MinAtarSpaceInvadersRules, TheCannonReloadsInFiveFrames) {
  auto bullets = [&] {
    int n = 0;
    for (auto b : s().friendly_bullets) n += b;
    return n;
  };
  for (int t = 0; t < 5; ++t) game.step(fire, rng);
  EXPECT_EQ(bullets(), 1);  // only frame 1 fired
  EXPECT_TRUE(SpaceInvaders::State::at(s().friendly_bullets, 4, 5));
  game.step(fire, rng);  // frame 6 fires again, as the first bullet hits
  EXPECT_EQ(bullets(), 1);
  EXPECT_TRUE(SpaceInvaders::State::at(s().friendly_bullets, 8, 5));
  EXPECT_EQ(s().aliens_left(), 23);
}

TEST_F(MinAtarSpaceInvadersRules, AnEnemyBulletOnTheCannonEndsTheGame) {
  SpaceInvaders::State::set(s().enemy_bullets, 8, 5, true);
  EXPECT_TRUE(game.step(noop, rng).terminal);
  // dodging it does not
  game.reset(rng);
  SpaceInvaders::State::set(s().enemy_bullets, 8, 5, true);
  EXPECT_FALSE(game.step(left, rng).terminal);
}

TEST_F(MinAtarSpaceInvadersRules, TheNearestAlienShoots) {
  s().aliens.fill(0);
  SpaceInvaders::State::set(s().aliens, 1, 2, true);
  SpaceInvaders::State::set(s().aliens, 0, 8, true);
  SpaceInvaders::State::set(s().aliens, 3, 8, true);
  s().cannon_x = 7;
  s().shot_timer = 0;
  s().move_timer = 5;
  game.step(noop, rng);
  EXPECT_TRUE(SpaceInvaders::State::at(s().enemy_bullets, 3, 8));  // the lowest alien of the nearest column
  int bullets = 0;
  for (auto b : s().enemy_bullets) bullets += b;
  EXPECT_EQ(bullets, 1);
}

TEST_F(MinAtarSpaceInvadersRules, AliensMarchThenStepDownAndTurnAtTheEdge) {
  for (int t = 0; t < 13; ++t) game.step(noop, rng);  // the first move is on frame 13
  EXPECT_TRUE(SpaceInvaders::State::at(s().aliens, 0, 1));
  EXPECT_FALSE(SpaceInvaders::State::at(s().aliens, 0, 7));
  EXPECT_EQ(s().alien_dir, -1);

  only_alien(4, 0);
  s().move_timer = 0;
  game.step(noop, rng);
  EXPECT_TRUE(SpaceInvaders::State::at(s().aliens, 5, 0));
  EXPECT_EQ(s().alien_dir, 1);
  EXPECT_EQ(s().move_timer, 0);  // the last alien moves every frame
  game.step(noop, rng);
  EXPECT_TRUE(SpaceInvaders::State::at(s().aliens, 5, 1));
}

TEST_F(MinAtarSpaceInvadersRules, AliensReachingTheBottomEndTheGame) {
  only_alien(8, 0);
  s().cannon_x = 0;
  s().move_timer = 0;
  EXPECT_TRUE(game.step(noop, rng).terminal);  // stepped down onto the cannon
  only_alien(9, 9);
  s().alien_dir = 1;
  s().cannon_x = 3;
  s().move_timer = 0;
  EXPECT_TRUE(game.step(noop, rng).terminal);  // at the edge of the bottom row
}

TEST_F(MinAtarSpaceInvadersRules, AClearedWaveIsReplacedByAFasterOne) {
  only_alien(3, 5);
  SpaceInvaders::State::set(s().friendly_bullets, 4, 5, true);
  const Outcome o = game.step(noop, rng);
  EXPECT_EQ(o.reward, 1);
  EXPECT_EQ(s().aliens_left(), 24);
  EXPECT_EQ(s().move_interval, SpaceInvaders::kEnemyMoveInterval - 1);
  EXPECT_EQ(s().ramp_index, 1);

  SpaceInvaders flat(false);
  flat.reset(rng);
  flat.state().aliens.fill(0);
  SpaceInvaders::State::set(flat.state().aliens, 3, 5, true);
  SpaceInvaders::State::set(flat.state().friendly_bullets, 4, 5, true);
  flat.step(noop, rng);
  EXPECT_EQ(flat.state().aliens_left(), 24);
  EXPECT_EQ(flat.state().move_interval, SpaceInvaders::kEnemyMoveInterval);
}

TEST(MinAtarSpaceInvaders, ObservationMarksTheMarchDirection) {
  auto env = make_exact("minatar/SpaceInvaders-v0");
  std::vector<float> obs(env->spec().observation.dim());
  env->reset(0, obs);
  EXPECT_EQ(channel_sum(obs, 6, SpaceInvaders::alien), 24.0f);
  EXPECT_EQ(channel_sum(obs, 6, SpaceInvaders::alien_left), 24.0f);
  EXPECT_EQ(channel_sum(obs, 6, SpaceInvaders::alien_right), 0.0f);
  EXPECT_EQ(obs_at(obs, 6, 9, 5, SpaceInvaders::cannon), 1.0f);
}

// ---- every game through the Env interface ----

TEST(MinAtarPlugin, RegistersFiveGamesWithImageShapes) {
  const PluginDescriptor* d = xplore_plugin_descriptor();
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(d->abi_version, kAbiVersion);
  EXPECT_STREQ(d->plugin_name, "minatar");
  const std::vector<std::size_t> channels = {4, 7, 4, 10, 6};
  std::set<std::string> ids, expected;
  for (const ComponentEntry& e : d->components()->entries()) ids.insert(e.id);
  for (const auto& id : kIds) expected.insert({id, id.substr(0, id.size() - 1) + "1"});  // -v0 and -v1
  EXPECT_EQ(ids, expected);
  for (std::size_t i = 0; i < kIds.size(); ++i) {
    auto env = make(kIds[i]);
    const EnvSpec& spec = env->spec();
    EXPECT_TRUE(spec.action.is_discrete()) << kIds[i];
    EXPECT_EQ(spec.action.n(), 6) << kIds[i];
    EXPECT_EQ(spec.observation.dim(), 100 * channels[i]) << kIds[i];
    EXPECT_EQ(spec.observation.low()[0], 0.0f);
    EXPECT_EQ(spec.observation.high()[0], 1.0f);
    EXPECT_EQ(spec.observation_shape, (std::vector<std::size_t>{10, 10, channels[i]})) << kIds[i];
    EXPECT_EQ(spec.max_episode_steps, 10000) << kIds[i];
    const ParamSchema& schema = entry(kIds[i]).schema;
    ASSERT_NE(schema.find("sticky_action_prob"), nullptr);
    EXPECT_EQ(std::get<double>(schema.find("sticky_action_prob")->default_value), 0.1);
    ASSERT_NE(schema.find("max_episode_steps"), nullptr);
    const bool ramps = i >= 2;  // Asterix, Seaquest and Space Invaders
    EXPECT_EQ(schema.find("difficulty_ramping") != nullptr, ramps) << kIds[i];
  }
  Params bad;
  bad.set("sticky_action_prob", 1.5);
  EXPECT_THROW(apply_schema(entry("minatar/Breakout-v0").schema, bad), ParamError);
}

// The -v1 ids take MinAtar's minimal action sets (minatar's Environment.minimal_action_set():
// breakout [0, 1, 3], freeway [0, 2, 4], asterix [0, 1, 2, 3, 4], seaquest all six,
// space_invaders [0, 1, 3, 5]); index i plays the set's i-th action
TEST(MinAtarPlugin, V1IdsTakeTheMinimalActionSets) {
  const std::vector<std::pair<std::string, std::vector<Action>>> sets = {
      {"minatar/Breakout-v1", {noop, left, right}},
      {"minatar/Freeway-v1", {noop, up, down}},
      {"minatar/Asterix-v1", {noop, left, up, right, down}},
      {"minatar/Seaquest-v1", {noop, left, up, right, down, fire}},
      {"minatar/SpaceInvaders-v1", {noop, left, right, fire}}};
  for (const auto& [id, actions] : sets) {
    Params p;
    p.set("sticky_action_prob", 0.0);
    auto env = entry(id).make_env(apply_schema(entry(id).schema, p), EnvContext{"test"});
    auto* game_env = dynamic_cast<GameEnv*>(env.get());
    ASSERT_NE(game_env, nullptr) << id;
    EXPECT_EQ(env->spec().action.n(), static_cast<std::int64_t>(actions.size())) << id;
    std::vector<float> obs(env->spec().observation.dim());
    for (std::size_t i = 0; i < actions.size(); ++i) {
      env->reset(1, obs);
      const float a = static_cast<float>(i);
      env->step(std::span<const float>(&a, 1), obs);
      EXPECT_EQ(game_env->last_action(), actions[i]) << id << " index " << i;
    }
    env->reset(1, obs);
    const float out_of_set = static_cast<float>(actions.size());
    EXPECT_THROW(env->step(std::span<const float>(&out_of_set, 1), obs), EnvUsageError) << id;
  }
}

TEST(MinAtarEnv, KeepsTheEnvProtocol) {
  for (const std::string& id : kIds) {
    auto env = make(id);
    std::vector<float> obs(env->spec().observation.dim()), small(3);
    EXPECT_THROW(act(*env, noop, obs), EnvUsageError) << id;  // before reset
    EXPECT_THROW(env->reset(0, small), EnvUsageError) << id;
    env->reset(0, obs);
    for (float bad : {0.5f, 6.0f, -1.0f, std::numeric_limits<float>::quiet_NaN()}) {
      const float action[1] = {bad};
      EXPECT_THROW(env->step(action, obs), EnvUsageError) << id << " action " << bad;
    }
    const float two[2] = {0.0f, 1.0f};
    EXPECT_THROW(env->step(two, obs), EnvUsageError) << id;
    EXPECT_THROW(act(*env, noop, small), EnvUsageError) << id;
    for (int a = 0; a < kNumActions; ++a) EXPECT_NO_THROW(act(*env, a, obs)) << id << " action " << a;
  }
}

TEST(MinAtarEnv, TruncatesAtMaxEpisodeSteps) {
  Params p;
  p.set("max_episode_steps", std::int64_t{40});
  auto env = make("minatar/Freeway-v0", p);
  EXPECT_EQ(env->spec().max_episode_steps, 40);
  std::vector<float> obs(env->spec().observation.dim());
  env->reset(0, obs);
  for (int t = 1; t <= 40; ++t) {
    const StepResult r = act(*env, noop, obs);
    ASSERT_FALSE(r.terminated);
    ASSERT_EQ(r.truncated, t == 40) << t;
  }
  EXPECT_THROW(act(*env, noop, obs), EnvUsageError);
}

// observations and rewards of `steps` uniformly random actions after reset(seed)
std::vector<float> rollout(GameEnv& env, std::uint64_t seed, int steps) {
  std::vector<float> obs(env.spec().observation.dim()), trace;
  Rng actions(77);
  env.reset(seed, obs);
  for (int t = 0; t < steps; ++t) {
    const StepResult r = act(env, static_cast<int>(actions.integer(kNumActions)), obs);
    trace.insert(trace.end(), obs.begin(), obs.end());
    trace.push_back(r.reward);
    if (r.terminated || r.truncated) env.reset(std::nullopt, obs);
  }
  return trace;
}

TEST(MinAtarEnv, TheSeedFixesTheRollout) {
  for (const std::string& id : kIds) {
    auto a = make(id), b = make(id);
    EXPECT_EQ(rollout(*a, 9, 600), rollout(*b, 9, 600)) << id;
    EXPECT_EQ(rollout(*a, 9, 600), rollout(*a, 9, 600)) << id;
    EXPECT_NE(rollout(*a, 9, 600), rollout(*a, 10, 600)) << id;
  }
}

TEST(MinAtarEnv, StickyActionsRepeatThePreviousActionAtTheirRate) {
  for (double p : {0.0, 0.1, 0.5}) {
    Params given;
    given.set("sticky_action_prob", p);
    auto env = make("minatar/SpaceInvaders-v0", given);
    std::vector<float> obs(env->spec().observation.dim());
    Rng choose(3);
    env->reset(0, obs);
    const int steps = 20000;
    int repeated = 0;
    for (int t = 0; t < steps; ++t) {
      // always ask for something other than what was played last
      const int previous = env->last_action();
      const int asked = (previous + 1 + static_cast<int>(choose.integer(kNumActions - 1))) % kNumActions;
      const StepResult r = act(*env, asked, obs);
      if (env->last_action() != asked) {
        ASSERT_EQ(env->last_action(), previous);
        ++repeated;
      }
      if (r.terminated || r.truncated) env->reset(std::nullopt, obs);
    }
    const double rate = static_cast<double>(repeated) / steps;
    const double sigma = std::sqrt(p * (1 - p) / steps);
    EXPECT_NEAR(rate, p, 5 * sigma + 1e-12) << "sticky_action_prob " << p;
  }
  // with probability 1 the first action (noop) is played for ever: the paddle never moves
  Params always;
  always.set("sticky_action_prob", 1.0);
  auto env = make("minatar/Breakout-v0", always);
  std::vector<float> obs(env->spec().observation.dim());
  env->reset(0, obs);
  for (int t = 0; t < 5; ++t) act(*env, left, obs);
  EXPECT_EQ(dynamic_cast<Breakout&>(env->game()).state().paddle_x, 4);
  EXPECT_EQ(env->last_action(), noop);
}

TEST(MinAtarEnv, ASavedStateContinuesIdentically) {
  for (const std::string& id : kIds) {
    auto env = make(id);
    std::vector<float> obs(env->spec().observation.dim());
    Rng actions(5);
    env->reset(2, obs);
    for (int t = 0; t < 150; ++t) {
      const StepResult r = act(*env, static_cast<int>(actions.integer(kNumActions)), obs);
      if (r.terminated || r.truncated) env->reset(std::nullopt, obs);
    }
    ArchiveWriter w;
    ASSERT_TRUE(env->save_state(w));
    const auto bytes = w.serialize();
    auto copy = make(id);
    copy->load_state(ArchiveReader::parse(bytes));
    EXPECT_EQ(copy->steps(), env->steps());
    std::vector<float> obs_copy(obs.size());
    for (int t = 0; t < 500; ++t) {
      const int action = static_cast<int>(actions.integer(kNumActions));
      const StepResult r1 = act(*env, action, obs);
      const StepResult r2 = act(*copy, action, obs_copy);
      ASSERT_EQ(obs, obs_copy) << id << " step " << t;
      ASSERT_EQ(r1.reward, r2.reward);
      ASSERT_EQ(r1.terminated, r2.terminated);
      if (r1.terminated || r1.truncated) {
        env->reset(std::nullopt, obs);
        copy->reset(std::nullopt, obs_copy);
      }
    }
  }
  // a state of one game does not load into another
  auto breakout = make("minatar/Breakout-v0");
  std::vector<float> obs(breakout->spec().observation.dim());
  breakout->reset(0, obs);
  ArchiveWriter w;
  breakout->save_state(w);
  auto seaquest = make("minatar/Seaquest-v0");
  EXPECT_THROW(seaquest->load_state(ArchiveReader::from(w)), ArchiveError);
  auto asterix = make("minatar/Asterix-v0");
  EXPECT_THROW(asterix->load_state(ArchiveReader::from(w)), ArchiveError);
}

TEST(MinAtarEnv, RendersOneColourPerChannelOnADarkBackground) {
  auto env = make_exact("minatar/Breakout-v0");
  std::vector<float> obs(env->spec().observation.dim());
  env->reset(0, obs);
  Frame f;
  ASSERT_TRUE(env->render(100, 120, f));
  ASSERT_EQ(f.width, 100);
  ASSERT_EQ(f.height, 100);
  ASSERT_EQ(f.rgb.size(), 100u * 100u * 3u);
  auto pixel = [&](int row, int col) {  // the middle of a cell
    const std::size_t i = (static_cast<std::size_t>(row * 10 + 5) * f.width + col * 10 + 5) * 3;
    return std::vector<int>{f.rgb[i], f.rgb[i + 1], f.rgb[i + 2]};
  };
  const std::vector<int> background = pixel(6, 5);
  EXPECT_LT(background[0] + background[1] + background[2], 100);  // dark
  const std::vector<int> paddle = pixel(9, 4), brick = pixel(2, 5);
  EXPECT_GT(paddle[0] + paddle[1] + paddle[2], 300);
  EXPECT_NE(paddle, brick);
  EXPECT_NE(brick, background);
  EXPECT_EQ(pixel(1, 0), brick);
  // the size follows the request, rounded to whole cells; every game renders
  ASSERT_TRUE(env->render(64, 48, f));
  EXPECT_EQ(f.width, 50);
  EXPECT_EQ(f.height, 50);
  ASSERT_TRUE(env->render(1, 1, f));
  EXPECT_EQ(f.width, 10);
  for (const std::string& id : kIds) {
    auto e = make(id);
    std::vector<float> o(e->spec().observation.dim());
    e->reset(0, o);
    ASSERT_TRUE(e->render(200, 200, f)) << id;
    EXPECT_EQ(f.width, 200);
    EXPECT_EQ(f.rgb.size(), 200u * 200u * 3u);
  }
}

// The mean return of a uniformly random policy over 100 seeded episodes (seeds 0..99),
// with sticky actions 0.1 as by default. Printed for the README; the bounds catch rules
// that are badly broken (a game that never pays, or pays far too much).
TEST(MinAtarEnv, RandomPolicyReturns) {
  struct Expect {
    std::string id;
    double low, high;
  };
  const std::vector<Expect> expect = {{"minatar/Breakout-v0", 0.2, 3.0},
                                      {"minatar/Freeway-v0", 0.0, 1.0},
                                      {"minatar/Asterix-v0", 0.1, 3.0},
                                      {"minatar/Seaquest-v0", 0.0, 1.5},
                                      {"minatar/SpaceInvaders-v0", 1.0, 8.0}};
  for (const Expect& x : expect) {
    auto env = make(x.id);
    std::vector<float> obs(env->spec().observation.dim());
    const int episodes = 100;
    double sum = 0, sum_sq = 0, length = 0;
    for (int e = 0; e < episodes; ++e) {
      Rng actions = Rng(2024).derive(static_cast<std::uint64_t>(e));
      env->reset(static_cast<std::uint64_t>(e), obs);
      double ret = 0;
      StepResult r;
      do {
        r = act(*env, static_cast<int>(actions.integer(kNumActions)), obs);
        ret += r.reward;
        ++length;
      } while (!r.terminated && !r.truncated);
      sum += ret;
      sum_sq += ret * ret;
    }
    const double mean = sum / episodes;
    const double sd = std::sqrt(std::max(0.0, sum_sq / episodes - mean * mean));
    std::printf("[ random   ] %-26s mean return %.3f (sd %.3f), mean length %.1f over %d episodes\n",
                x.id.c_str(), mean, sd, length / episodes, episodes);
    EXPECT_GE(mean, x.low) << x.id;
    EXPECT_LE(mean, x.high) << x.id;
  }
}

}  // namespace
}  // namespace xplore::minatar
