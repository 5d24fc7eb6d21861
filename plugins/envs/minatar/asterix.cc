// SPDX-License-Identifier: MIT
// minatar/Asterix-v0: MinAtar's Asterix rules (Young and Tian, 2019), written from the paper's description.
#include "asterix.h"

#include <algorithm>

namespace xplore::minatar {
namespace {

constexpr Layer kAsterixLayers[] = {
    {Asterix::trail, {90, 80, 120}},
    {Asterix::gold, {245, 200, 60}},
    {Asterix::enemy, {210, 60, 70}},
    {Asterix::player, {90, 200, 240}},
};

}  // namespace

void Asterix::reset(Rng&) { s_ = State{}; }

void Asterix::spawn(Rng& rng) {
  // a side and a kind are drawn first, then a free lane (none free: nothing spawns)
  const bool rightwards = rng.uniform() < 0.5f;
  const bool is_gold = rng.uniform() < 1.0f / 3.0f;
  int free[kSlots];
  int n = 0;
  for (int i = 0; i < kSlots; ++i)
    if (!s_.entities[i].alive) free[n++] = i;
  if (n == 0) return;
  Entity& e = s_.entities[free[rng.integer(n)]];
  e.alive = true;
  e.x = rightwards ? 0 : kSize - 1;
  e.rightwards = rightwards;
  e.is_gold = is_gold;
}

void Asterix::touch(Entity& e, Outcome& o) const {
  if (e.is_gold) {
    e.alive = false;
    o.reward += 1;
  } else {
    o.terminal = true;
  }
}

Outcome Asterix::step(Action a, Rng& rng) {
  Outcome o;
  if (s_.spawn_timer == 0) {
    spawn(rng);
    s_.spawn_timer = s_.spawn_speed;
  }

  // the player moves in four directions, kept off the top and bottom rows
  if (a == left) s_.player_x = std::max(0, s_.player_x - 1);
  else if (a == right) s_.player_x = std::min(kSize - 1, s_.player_x + 1);
  else if (a == up) s_.player_y = std::max(1, s_.player_y - 1);
  else if (a == down) s_.player_y = std::min(kSize - 2, s_.player_y + 1);

  // contact after the player's move, then again after the entities' move
  for (int i = 0; i < kSlots; ++i) {
    Entity& e = s_.entities[i];
    if (e.alive && e.x == s_.player_x && i + 1 == s_.player_y) touch(e, o);
  }
  if (s_.move_timer == 0) {
    s_.move_timer = s_.move_speed;
    for (int i = 0; i < kSlots; ++i) {
      Entity& e = s_.entities[i];
      if (!e.alive) continue;
      e.x += e.rightwards ? 1 : -1;
      if (e.x < 0 || e.x > kSize - 1) {
        e = Entity{};  // left the screen
      } else if (e.x == s_.player_x && i + 1 == s_.player_y) {
        touch(e, o);
      }
    }
  }

  --s_.spawn_timer;
  --s_.move_timer;

  // difficulty: after each ramp interval, spawn faster, and every second time move faster
  if (ramping_ && (s_.spawn_speed > 1 || s_.move_speed > 1)) {
    if (s_.ramp_timer >= 0) {
      --s_.ramp_timer;
    } else {
      if (s_.move_speed > 1 && s_.ramp_index % 2 == 1) --s_.move_speed;
      if (s_.spawn_speed > 1) --s_.spawn_speed;
      ++s_.ramp_index;
      s_.ramp_timer = kRampInterval;
    }
  }
  return o;
}

void Asterix::draw(Grid& grid) const {
  grid.set(s_.player_y, s_.player_x, player);
  for (int i = 0; i < kSlots; ++i) {
    const Entity& e = s_.entities[i];
    if (!e.alive) continue;
    grid.set(i + 1, e.x, e.is_gold ? gold : enemy);
    const int back = e.rightwards ? e.x - 1 : e.x + 1;
    if (back >= 0 && back < kSize) grid.set(i + 1, back, trail);
  }
}

void Asterix::save(StateWriter& out) const {
  out.put(s_.player_x);
  out.put(s_.player_y);
  for (const Entity& e : s_.entities) {
    out.put(e.alive);
    out.put(e.x);
    out.put(e.rightwards);
    out.put(e.is_gold);
  }
  for (int v : {s_.spawn_speed, s_.spawn_timer, s_.move_speed, s_.move_timer, s_.ramp_timer, s_.ramp_index}) out.put(v);
}

void Asterix::load(StateReader& in) {
  State s;
  s.player_x = in.get(0, kSize - 1);
  s.player_y = in.get(1, kSize - 2);
  for (Entity& e : s.entities) {
    e.alive = in.get(0, 1) != 0;
    e.x = in.get(0, kSize - 1);
    e.rightwards = in.get(0, 1) != 0;
    e.is_gold = in.get(0, 1) != 0;
  }
  s.spawn_speed = in.get(1, kInitSpawnSpeed);
  s.spawn_timer = in.get(-1, kInitSpawnSpeed);
  s.move_speed = in.get(1, kInitMoveInterval);
  s.move_timer = in.get(-1, kInitMoveInterval);
  s.ramp_timer = in.get(-1, kRampInterval);
  s.ramp_index = in.get(0, 1 << 30);
  s_ = s;
}

std::span<const Layer> Asterix::layers() const { return kAsterixLayers; }

}  // namespace xplore::minatar
