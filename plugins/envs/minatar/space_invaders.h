// SPDX-License-Identifier: MIT
// minatar/SpaceInvaders-v0: a cannon shoots down a marching block of aliens that shoot back.
#pragma once

#include <array>
#include <cstdint>

#include "game_env.h"

namespace xplore::minatar {

class SpaceInvaders : public Game {
 public:
  enum Channel { cannon = 0, alien = 1, alien_left = 2, alien_right = 3, friendly_bullet = 4, enemy_bullet = 5 };
  static constexpr int kChannels = 6;
  static constexpr int kShotCoolDown = 5;        // frames between the player's shots
  static constexpr int kEnemyMoveInterval = 12;  // frames between alien moves in the first wave
  static constexpr int kEnemyShotInterval = 10;  // frames between alien shots
  static constexpr int kFastestInterval = 6;     // waves stop speeding up here

  using Map = std::array<std::uint8_t, kSize * kSize>;  // row-major, 1 where something is

  struct State {
    int cannon_x = 5;  // the cannon sits on the bottom row
    Map aliens{};
    Map friendly_bullets{};
    Map enemy_bullets{};
    int alien_dir = -1;  // -1 marching left, +1 right
    int move_interval = kEnemyMoveInterval;
    int move_timer = kEnemyMoveInterval;
    int shot_timer = kEnemyShotInterval;  // the aliens' next shot
    int cannon_timer = 0;                 // the player's next shot
    int ramp_index = 0;                   // waves cleared with the ramp on

    static bool at(const Map& m, int row, int col) { return m[row * kSize + col] != 0; }
    static void set(Map& m, int row, int col, bool on) { m[row * kSize + col] = on ? 1 : 0; }
    // Puts a fresh wave of 4 x 6 aliens at the top.
    void fill_wave();
    int aliens_left() const;
  };

  // `ramping` makes each new wave faster than the last.
  explicit SpaceInvaders(bool ramping);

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
  bool ramping_;
  State s_;
};

}  // namespace xplore::minatar
