// SPDX-License-Identifier: MIT
// minatar/Breakout-v0: MinAtar's Breakout rules (Young and Tian, 2019), written from the paper's description.
#include "breakout.h"

#include <algorithm>

namespace xplore::minatar {
namespace {

// reflections of a diagonal direction: off a side wall, off a ceiling or brick, and off
// the paddle's edge (which sends the ball back the way it came)
constexpr int kMirrorX[4] = {Breakout::up_right, Breakout::up_left, Breakout::down_left, Breakout::down_right};
constexpr int kMirrorY[4] = {Breakout::down_left, Breakout::down_right, Breakout::up_right, Breakout::up_left};
constexpr int kReverse[4] = {Breakout::down_right, Breakout::down_left, Breakout::up_left, Breakout::up_right};
constexpr int kStepX[4] = {-1, 1, 1, -1};
constexpr int kStepY[4] = {-1, -1, 1, 1};

constexpr Layer kBreakoutLayers[] = {
    {Breakout::brick, {196, 72, 60}},
    {Breakout::trail, {120, 96, 40}},
    {Breakout::ball, {250, 214, 80}},
    {Breakout::paddle, {225, 225, 235}},
};

}  // namespace

void Breakout::State::fill_wall() {
  for (int row = 1; row <= 3; ++row)
    for (int col = 0; col < kSize; ++col) set_brick(row, col, true);
}

int Breakout::State::bricks_left() const {
  int n = 0;
  for (auto b : bricks) n += b;
  return n;
}

Breakout::Breakout() { s_.fill_wall(); }

void Breakout::reset(Rng& rng) {
  s_ = State{};
  // the ball starts on row 3 at one of the side walls, heading down and inwards
  const bool from_right = rng.integer(2) == 1;
  s_.ball_x = from_right ? kSize - 1 : 0;
  s_.ball_dir = from_right ? down_left : down_right;
  s_.last_x = s_.ball_x;
  s_.last_y = s_.ball_y;
  s_.fill_wall();
}

Outcome Breakout::step(Action a, Rng&) {
  Outcome o;
  // a ball on the bottom row was missed: the game is over and nothing moves any more
  if (s_.ball_y == kSize - 1) {
    o.terminal = true;
    return o;
  }
  // the paddle moves first
  if (a == left) s_.paddle_x = std::max(0, s_.paddle_x - 1);
  else if (a == right) s_.paddle_x = std::min(kSize - 1, s_.paddle_x + 1);

  // then the ball takes one diagonal step
  s_.last_x = s_.ball_x;
  s_.last_y = s_.ball_y;
  int x = s_.ball_x + kStepX[s_.ball_dir];
  int y = s_.ball_y + kStepY[s_.ball_dir];

  bool hit_brick = false;
  if (x < 0 || x > kSize - 1) {  // a side wall
    x = std::clamp(x, 0, kSize - 1);
    s_.ball_dir = kMirrorX[s_.ball_dir];
  }
  if (y < 0) {  // the ceiling
    y = 0;
    s_.ball_dir = kMirrorY[s_.ball_dir];
  } else if (s_.brick_at(y, x)) {
    // a brick breaks (one per frame: a ball still touching bricks after a strike passes)
    hit_brick = true;
    if (!s_.strike) {
      o.reward += 1;
      s_.strike = true;
      s_.set_brick(y, x, false);
      y = s_.last_y;
      s_.ball_dir = kMirrorY[s_.ball_dir];
    }
  } else if (y == kSize - 1) {  // the paddle's row
    if (s_.bricks_left() == 0) s_.fill_wall();
    if (s_.ball_x == s_.paddle_x) {  // straight onto the paddle: bounce up
      s_.ball_dir = kMirrorY[s_.ball_dir];
      y = s_.last_y;
    } else if (x == s_.paddle_x) {  // onto its edge: back the way it came
      s_.ball_dir = kReverse[s_.ball_dir];
      y = s_.last_y;
    } else {  // missed
      o.terminal = true;
    }
  }
  if (!hit_brick) s_.strike = false;
  s_.ball_x = x;
  s_.ball_y = y;
  return o;
}

void Breakout::draw(Grid& grid) const {
  grid.set(s_.ball_y, s_.ball_x, ball);
  grid.set(kSize - 1, s_.paddle_x, paddle);
  grid.set(s_.last_y, s_.last_x, trail);
  for (int row = 0; row < kSize; ++row)
    for (int col = 0; col < kSize; ++col)
      if (s_.brick_at(row, col)) grid.set(row, col, brick);
}

void Breakout::save(StateWriter& out) const {
  for (int v : {s_.ball_x, s_.ball_y, s_.ball_dir, s_.last_x, s_.last_y, s_.paddle_x}) out.put(v);
  out.put(s_.strike);
  for (auto b : s_.bricks) out.put(b);
}

void Breakout::load(StateReader& in) {
  State s;
  s.ball_x = in.get(0, kSize - 1);
  s.ball_y = in.get(0, kSize - 1);
  s.ball_dir = in.get(0, 3);
  s.last_x = in.get(0, kSize - 1);
  s.last_y = in.get(0, kSize - 1);
  s.paddle_x = in.get(0, kSize - 1);
  s.strike = in.get(0, 1) != 0;
  for (auto& b : s.bricks) b = static_cast<std::uint8_t>(in.get(0, 1));
  s_ = s;
}

std::span<const Layer> Breakout::layers() const { return kBreakoutLayers; }

}  // namespace xplore::minatar
