// SPDX-License-Identifier: MIT
// minatar/SpaceInvaders-v0: MinAtar's Space Invaders rules (Young and Tian, 2019), written from the paper's description.
#include "space_invaders.h"

#include <algorithm>
#include <cstdlib>

namespace xplore::minatar {
namespace {

using Map = SpaceInvaders::Map;

constexpr Layer kSpaceInvadersLayers[] = {
    {SpaceInvaders::alien, {130, 220, 120}},          {SpaceInvaders::alien_left, {110, 210, 150}},
    {SpaceInvaders::alien_right, {150, 220, 100}},    {SpaceInvaders::enemy_bullet, {240, 80, 90}},
    {SpaceInvaders::friendly_bullet, {250, 235, 120}}, {SpaceInvaders::cannon, {110, 170, 250}},
};

// Shifts every row of `m` by `rows` (positive: down), wrapping around the grid.
Map roll_rows(const Map& m, int rows) {
  Map out{};
  for (int r = 0; r < kSize; ++r)
    for (int c = 0; c < kSize; ++c) out[((r + rows + kSize) % kSize) * kSize + c] = m[r * kSize + c];
  return out;
}

// Shifts every column of `m` by `cols` (positive: right), wrapping around the grid.
Map roll_cols(const Map& m, int cols) {
  Map out{};
  for (int r = 0; r < kSize; ++r)
    for (int c = 0; c < kSize; ++c) out[r * kSize + (c + cols + kSize) % kSize] = m[r * kSize + c];
  return out;
}

bool any_in_column(const Map& m, int col) {
  for (int r = 0; r < kSize; ++r)
    if (m[r * kSize + col]) return true;
  return false;
}

bool any_in_row(const Map& m, int row) {
  for (int c = 0; c < kSize; ++c)
    if (m[row * kSize + c]) return true;
  return false;
}

}  // namespace

void SpaceInvaders::State::fill_wave() {
  for (int r = 0; r < 4; ++r)
    for (int c = 2; c < 8; ++c) set(aliens, r, c, true);
}

int SpaceInvaders::State::aliens_left() const {
  int n = 0;
  for (auto a : aliens) n += a;
  return n;
}

SpaceInvaders::SpaceInvaders(bool ramping) : ramping_(ramping) { s_.fill_wave(); }

void SpaceInvaders::reset(Rng&) {
  s_ = State{};
  s_.fill_wave();
}

Outcome SpaceInvaders::step(Action a, Rng&) {
  Outcome o;
  const int bottom = kSize - 1;
  if (a == fire && s_.cannon_timer == 0) {
    State::set(s_.friendly_bullets, bottom, s_.cannon_x, true);
    s_.cannon_timer = kShotCoolDown;
  } else if (a == left) {
    s_.cannon_x = std::max(0, s_.cannon_x - 1);
  } else if (a == right) {
    s_.cannon_x = std::min(bottom, s_.cannon_x + 1);
  }

  // bullets move one row a frame (the player's up, the aliens' down) and leave at the edge
  s_.friendly_bullets = roll_rows(s_.friendly_bullets, -1);
  for (int c = 0; c < kSize; ++c) State::set(s_.friendly_bullets, bottom, c, false);
  s_.enemy_bullets = roll_rows(s_.enemy_bullets, 1);
  for (int c = 0; c < kSize; ++c) State::set(s_.enemy_bullets, 0, c, false);
  if (State::at(s_.enemy_bullets, bottom, s_.cannon_x)) o.terminal = true;

  // the aliens march sideways; at an edge they step down and turn
  if (State::at(s_.aliens, bottom, s_.cannon_x)) o.terminal = true;
  if (s_.move_timer == 0) {
    // fewer aliens move more often; the last one moves every frame
    s_.move_timer = std::min(s_.aliens_left(), s_.move_interval);
    const bool at_edge = (s_.alien_dir < 0 && any_in_column(s_.aliens, 0)) ||
                         (s_.alien_dir > 0 && any_in_column(s_.aliens, bottom));
    if (at_edge) {
      s_.alien_dir = -s_.alien_dir;
      if (any_in_row(s_.aliens, bottom)) o.terminal = true;  // nowhere lower to go
      s_.aliens = roll_rows(s_.aliens, 1);
    } else {
      s_.aliens = roll_cols(s_.aliens, s_.alien_dir);
    }
    if (State::at(s_.aliens, bottom, s_.cannon_x)) o.terminal = true;
  }

  // the alien nearest the cannon's column (the lowest one of that column) shoots
  if (s_.shot_timer == 0) {
    s_.shot_timer = kEnemyShotInterval;
    for (int d = 0; d < kSize; ++d) {
      int col = -1;
      // columns in order of distance from the cannon, the left one first on a tie
      for (int c : {s_.cannon_x - d, s_.cannon_x + d}) {
        if (c >= 0 && c < kSize && any_in_column(s_.aliens, c)) {
          col = c;
          break;
        }
      }
      if (col < 0) continue;
      for (int r = bottom; r >= 0; --r) {
        if (State::at(s_.aliens, r, col)) {
          State::set(s_.enemy_bullets, r, col, true);
          break;
        }
      }
      break;
    }
  }

  // a bullet on an alien's cell destroys both
  for (std::size_t i = 0; i < s_.aliens.size(); ++i) {
    if (s_.aliens[i] && s_.friendly_bullets[i]) {
      s_.aliens[i] = 0;
      s_.friendly_bullets[i] = 0;
      o.reward += 1;
    }
  }

  if (s_.cannon_timer > 0) --s_.cannon_timer;
  --s_.move_timer;
  --s_.shot_timer;
  // a cleared wave is replaced by a new one, faster when the ramp is on
  if (s_.aliens_left() == 0) {
    if (ramping_ && s_.move_interval > kFastestInterval) {
      --s_.move_interval;
      ++s_.ramp_index;
    }
    s_.fill_wave();
  }
  return o;
}

void SpaceInvaders::draw(Grid& grid) const {
  grid.set(kSize - 1, s_.cannon_x, cannon);
  const int heading = s_.alien_dir < 0 ? alien_left : alien_right;
  for (int r = 0; r < kSize; ++r) {
    for (int c = 0; c < kSize; ++c) {
      if (State::at(s_.aliens, r, c)) {
        grid.set(r, c, alien);
        grid.set(r, c, heading);
      }
      if (State::at(s_.friendly_bullets, r, c)) grid.set(r, c, friendly_bullet);
      if (State::at(s_.enemy_bullets, r, c)) grid.set(r, c, enemy_bullet);
    }
  }
}

void SpaceInvaders::save(StateWriter& out) const {
  out.put(s_.cannon_x);
  for (const Map* m : {&s_.aliens, &s_.friendly_bullets, &s_.enemy_bullets})
    for (auto v : *m) out.put(v);
  for (int v : {s_.alien_dir, s_.move_interval, s_.move_timer, s_.shot_timer, s_.cannon_timer, s_.ramp_index}) out.put(v);
}

void SpaceInvaders::load(StateReader& in) {
  State s;
  s.cannon_x = in.get(0, kSize - 1);
  for (Map* m : {&s.aliens, &s.friendly_bullets, &s.enemy_bullets})
    for (auto& v : *m) v = static_cast<std::uint8_t>(in.get(0, 1));
  s.alien_dir = in.get(-1, 1);
  if (s.alien_dir == 0) throw ArchiveError("minatar: a saved SpaceInvaders state has alien direction 0");
  s.move_interval = in.get(1, kEnemyMoveInterval);
  s.move_timer = in.get(-1, kEnemyMoveInterval);
  s.shot_timer = in.get(-1, kEnemyShotInterval);
  s.cannon_timer = in.get(0, kShotCoolDown);
  s.ramp_index = in.get(0, 1 << 30);
  s_ = s;
}

std::span<const Layer> SpaceInvaders::layers() const { return kSpaceInvadersLayers; }

}  // namespace xplore::minatar
