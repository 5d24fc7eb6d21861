// SPDX-License-Identifier: MIT
// minatar/Seaquest-v0: a submarine shoots fish and enemy subs, rescues divers and surfaces for air.
#pragma once

#include <vector>

#include "game_env.h"

namespace xplore::minatar {

class Seaquest : public Game {
 public:
  enum Channel {
    sub_front = 0,
    sub_back = 1,
    friendly_bullet = 2,
    trail = 3,
    enemy_bullet = 4,
    enemy_fish = 5,
    enemy_sub = 6,
    oxygen_gauge = 7,
    diver_gauge = 8,
    diver = 9,
  };
  static constexpr int kChannels = 10;
  static constexpr int kMaxOxygen = 200;
  static constexpr int kMaxDivers = 6;
  static constexpr int kInitSpawnSpeed = 20;    // frames between enemy spawns at the start
  static constexpr int kDiverSpawnSpeed = 30;   // frames between diver spawns
  static constexpr int kInitMoveInterval = 5;   // frames between enemy moves at the start
  static constexpr int kShotCoolDown = 5;       // frames between the player's shots
  static constexpr int kEnemyShotInterval = 10; // frames between an enemy sub's shots
  static constexpr int kDiverMoveInterval = 5;  // frames between diver moves

  // Anything that crosses the screen: bullets, fish, enemy subs and divers.
  struct Mover {
    int x = 0;
    int y = 0;
    bool rightwards = true;
    int move_timer = 0;  // fish, subs and divers: frames until the next move
    int shot_timer = 0;  // enemy subs: frames until the next shot
  };

  struct State {
    int sub_x = 5;
    int sub_y = 0;  // row 0 is the surface
    bool facing_right = false;
    int oxygen = kMaxOxygen;
    int divers_held = 0;
    std::vector<Mover> friendly_bullets, enemy_bullets, fish, subs, divers;
    int enemy_spawn_speed = kInitSpawnSpeed;
    int enemy_spawn_timer = kInitSpawnSpeed;
    int diver_spawn_timer = kDiverSpawnSpeed;
    int move_speed = kInitMoveInterval;
    int ramp_index = 0;  // how many times the game has sped up
    int shot_timer = 0;
    bool surfaced = true;  // the sub was at the surface on the previous frame
  };

  // `ramping` turns on the difficulty ramp.
  explicit Seaquest(bool ramping);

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
  void spawn_enemy(Rng& rng);
  void spawn_diver(Rng& rng);
  // The reward for surfacing with at least one diver; refills oxygen and ramps difficulty.
  int surface();
  bool on_sub(const Mover& m) const { return m.x == s_.sub_x && m.y == s_.sub_y; }
  // Moves enemies of one kind; subs also shoot.
  void move_enemies(std::vector<Mover>& enemies, bool shoots, Outcome& o);

  bool ramping_;
  State s_;
};

}  // namespace xplore::minatar
