// SPDX-License-Identifier: MIT
// minatar/Freeway-v0: walk a chicken up across eight lanes of traffic, as often as time allows.
#pragma once

#include <array>

#include "game_env.h"

namespace xplore::minatar {

class Freeway : public Game {
 public:
  // The five speed channels mark each car's trail; speed1 is the fastest car.
  enum Channel { chicken = 0, car = 1, speed1 = 2, speed2 = 3, speed3 = 4, speed4 = 5, speed5 = 6 };
  static constexpr int kChannels = 7;
  static constexpr int kCars = 8;          // one per lane, lanes are rows 1 to 8
  static constexpr int kChickenColumn = 4;
  static constexpr int kPlayerSpeed = 3;   // the chicken moves at most once every 3 frames
  static constexpr int kTimeLimit = 2500;  // the game ends on the frame after 2500 have elapsed

  struct Car {
    int x = 0;
    int row = 1;
    int timer = 1;  // frames until the next move
    int speed = 1;  // signed: the sign is the direction, |speed| + 1 frames per move
  };

  struct State {
    std::array<Car, kCars> cars{};
    int chicken_y = kSize - 1;
    int move_timer = kPlayerSpeed;
    int time_left = kTimeLimit;
  };

  Freeway();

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
  // Draws a new speed and direction for every car; `place` also puts them at column 0.
  void randomize_cars(Rng& rng, bool place);

  State s_;
};

}  // namespace xplore::minatar
