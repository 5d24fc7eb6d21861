// SPDX-License-Identifier: MIT
// minatar/Asterix-v0: collect gold and dodge enemies that cross the screen in eight lanes.
#pragma once

#include <array>

#include "game_env.h"

namespace xplore::minatar {

class Asterix : public Game {
 public:
  enum Channel { player = 0, enemy = 1, trail = 2, gold = 3 };
  static constexpr int kChannels = 4;
  static constexpr int kSlots = 8;            // one entity per lane, lanes are rows 1 to 8
  static constexpr int kRampInterval = 100;   // frames between difficulty steps
  static constexpr int kInitSpawnSpeed = 10;  // frames between spawns at the start
  static constexpr int kInitMoveInterval = 5; // frames between entity moves at the start

  struct Entity {
    bool alive = false;
    int x = 0;
    bool rightwards = true;  // moving towards larger x
    bool is_gold = false;
  };

  struct State {
    int player_x = 5;
    int player_y = 5;
    std::array<Entity, kSlots> entities{};  // slot i lives on row i + 1
    int spawn_speed = kInitSpawnSpeed;
    int spawn_timer = kInitSpawnSpeed;
    int move_speed = kInitMoveInterval;
    int move_timer = kInitMoveInterval;
    int ramp_timer = kRampInterval;
    int ramp_index = 0;  // how many times the game has sped up
  };

  // `ramping` turns on the difficulty ramp.
  explicit Asterix(bool ramping) : ramping_(ramping) {}

  int channels() const override { return kChannels; }
  void reset(Rng& rng) override;
  Outcome step(Action a, Rng& rng) override;
  void draw(Grid& grid) const override;
  void save(StateWriter& out) const override;
  void load(StateReader& in) override;
  std::span<const Layer> layers() const override;

  // The whole state, which tests may set to script a situation.
  State& state() { return s_; }
  const State& state() const { return s_; }

 private:
  void spawn(Rng& rng);
  // Resolves an entity on the player's cell: gold is collected, an enemy ends the game.
  void touch(Entity& e, Outcome& o) const;

  bool ramping_;
  State s_;
};

}  // namespace xplore::minatar
