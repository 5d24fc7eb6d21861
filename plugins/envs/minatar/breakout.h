// SPDX-License-Identifier: MIT
// minatar/Breakout-v0: bounce a ball off a paddle to break three rows of bricks.
#pragma once

#include <array>
#include <cstdint>

#include "game_env.h"

namespace xplore::minatar {

class Breakout : public Game {
 public:
  enum Channel { paddle = 0, ball = 1, trail = 2, brick = 3 };
  static constexpr int kChannels = 4;
  // The ball moves along diagonals only.
  enum Direction { up_left = 0, up_right = 1, down_right = 2, down_left = 3 };

  struct State {
    int ball_x = 0;
    int ball_y = 3;
    int ball_dir = down_right;
    int last_x = 0;  // the ball's previous cell (the trail channel)
    int last_y = 3;
    int paddle_x = 4;  // the paddle sits on the bottom row
    bool strike = false;  // the ball hit a brick on the previous frame
    std::array<std::uint8_t, kSize * kSize> bricks{};  // row-major, 1 where a brick stands

    bool brick_at(int row, int col) const { return bricks[row * kSize + col] != 0; }
    void set_brick(int row, int col, bool on) { bricks[row * kSize + col] = on ? 1 : 0; }
    // Fills rows 1 to 3 with bricks (the start wall, and each refill).
    void fill_wall();
    int bricks_left() const;
  };

  Breakout();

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
  State s_;
};

}  // namespace xplore::minatar
