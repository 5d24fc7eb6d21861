// SPDX-License-Identifier: MIT
// minatar/Seaquest-v0: MinAtar's Seaquest rules (Young and Tian, 2019), written from the paper's description.
#include "seaquest.h"

#include <algorithm>

namespace xplore::minatar {
namespace {

using Mover = Seaquest::Mover;

constexpr Layer kSeaquestLayers[] = {
    {Seaquest::oxygen_gauge, {60, 140, 220}},   {Seaquest::diver_gauge, {120, 220, 140}},
    {Seaquest::trail, {70, 70, 100}},           {Seaquest::diver, {120, 230, 150}},
    {Seaquest::enemy_fish, {230, 130, 60}},     {Seaquest::enemy_sub, {200, 60, 70}},
    {Seaquest::enemy_bullet, {255, 90, 200}},   {Seaquest::friendly_bullet, {250, 240, 120}},
    {Seaquest::sub_back, {200, 170, 40}},       {Seaquest::sub_front, {250, 215, 60}},
};

bool off_screen(int x) { return x < 0 || x > kSize - 1; }

// The index of the first mover on (x, y), or -1.
int find_at(const std::vector<Mover>& movers, int x, int y) {
  for (std::size_t i = 0; i < movers.size(); ++i)
    if (movers[i].x == x && movers[i].y == y) return static_cast<int>(i);
  return -1;
}

void erase_at(std::vector<Mover>& movers, int i) { movers.erase(movers.begin() + i); }

}  // namespace

Seaquest::Seaquest(bool ramping) : ramping_(ramping) {
  // room enough that play never allocates (at most a few dozen of each on screen)
  for (auto* v : {&s_.friendly_bullets, &s_.enemy_bullets, &s_.fish, &s_.subs, &s_.divers}) v->reserve(64);
}

void Seaquest::reset(Rng&) {
  // a fresh state that takes over the old lists' storage, emptied
  State fresh;
  auto reuse = [](std::vector<Mover>& old_list, std::vector<Mover>& new_list) {
    old_list.clear();
    new_list.swap(old_list);
  };
  reuse(s_.friendly_bullets, fresh.friendly_bullets);
  reuse(s_.enemy_bullets, fresh.enemy_bullets);
  reuse(s_.fish, fresh.fish);
  reuse(s_.subs, fresh.subs);
  reuse(s_.divers, fresh.divers);
  s_ = std::move(fresh);
}

void Seaquest::spawn_enemy(Rng& rng) {
  const bool rightwards = rng.uniform() < 0.5f;
  const bool is_sub = rng.uniform() < 1.0f / 3.0f;
  const int y = 1 + static_cast<int>(rng.integer(8));
  // no spawn into a lane where an enemy is heading the other way (they would collide)
  for (const auto* list : {&s_.subs, &s_.fish})
    for (const Mover& m : *list)
      if (m.y == y && m.rightwards != rightwards) return;
  Mover m;
  m.x = rightwards ? 0 : kSize - 1;
  m.y = y;
  m.rightwards = rightwards;
  m.move_timer = s_.move_speed;
  m.shot_timer = is_sub ? kEnemyShotInterval : 0;
  (is_sub ? s_.subs : s_.fish).push_back(m);
}

void Seaquest::spawn_diver(Rng& rng) {
  Mover m;
  m.rightwards = rng.uniform() < 0.5f;
  m.x = m.rightwards ? 0 : kSize - 1;
  m.y = 1 + static_cast<int>(rng.integer(8));
  m.move_timer = kDiverMoveInterval;
  s_.divers.push_back(m);
}

void Seaquest::move_enemies(std::vector<Mover>& enemies, bool shoots, Outcome& o) {
  for (int i = static_cast<int>(enemies.size()) - 1; i >= 0; --i) {
    Mover& e = enemies[i];
    if (on_sub(e)) o.terminal = true;
    bool removed = false;
    if (e.move_timer == 0) {
      e.move_timer = s_.move_speed;
      e.x += e.rightwards ? 1 : -1;
      if (off_screen(e.x)) {
        removed = true;
      } else if (on_sub(e)) {
        o.terminal = true;
      } else if (const int b = find_at(s_.friendly_bullets, e.x, e.y); b >= 0) {
        // swam into one of the player's bullets
        erase_at(s_.friendly_bullets, b);
        o.reward += 1;
        removed = true;
      }
    } else {
      --e.move_timer;
    }
    // a sub fires on its own clock, even on the frame it leaves or is shot
    if (shoots) {
      if (e.shot_timer == 0) {
        e.shot_timer = kEnemyShotInterval;
        s_.enemy_bullets.push_back(Mover{e.x, e.y, e.rightwards, 0, 0});
      } else {
        --e.shot_timer;
      }
    }
    if (removed) erase_at(enemies, i);
  }
}

int Seaquest::surface() {
  s_.surfaced = true;
  int reward = 0;
  if (s_.divers_held == kMaxDivers) {
    // all six divers leave the sub: a point for every tenth of the oxygen left
    s_.divers_held = 0;
    reward = s_.oxygen * 10 / kMaxOxygen;
  } else {
    --s_.divers_held;  // one diver leaves the sub
  }
  s_.oxygen = kMaxOxygen;
  if (ramping_ && (s_.enemy_spawn_speed > 1 || s_.move_speed > 2)) {
    if (s_.move_speed > 2 && s_.ramp_index % 2 == 1) --s_.move_speed;
    if (s_.enemy_spawn_speed > 1) --s_.enemy_spawn_speed;
    ++s_.ramp_index;
  }
  return reward;
}

Outcome Seaquest::step(Action a, Rng& rng) {
  Outcome o;
  if (s_.enemy_spawn_timer == 0) {
    spawn_enemy(rng);
    s_.enemy_spawn_timer = s_.enemy_spawn_speed;
  }
  if (s_.diver_spawn_timer == 0) {
    spawn_diver(rng);
    s_.diver_spawn_timer = kDiverSpawnSpeed;
  }

  // the player: fire from the front of the sub, or move (left and right also turn it)
  if (a == fire && s_.shot_timer == 0) {
    s_.friendly_bullets.push_back(Mover{s_.sub_x, s_.sub_y, s_.facing_right, 0, 0});
    s_.shot_timer = kShotCoolDown;
  } else if (a == left) {
    s_.sub_x = std::max(0, s_.sub_x - 1);
    s_.facing_right = false;
  } else if (a == right) {
    s_.sub_x = std::min(kSize - 1, s_.sub_x + 1);
    s_.facing_right = true;
  } else if (a == up) {
    s_.sub_y = std::max(0, s_.sub_y - 1);
  } else if (a == down) {
    s_.sub_y = std::min(kSize - 2, s_.sub_y + 1);
  }

  // the player's bullets fly one cell a frame; a fish, else a sub, on the new cell is shot
  auto& bullets = s_.friendly_bullets;
  for (int i = static_cast<int>(bullets.size()) - 1; i >= 0; --i) {
    Mover& b = bullets[i];
    b.x += b.rightwards ? 1 : -1;
    if (off_screen(b.x)) {
      erase_at(bullets, i);
    } else if (const int f = find_at(s_.fish, b.x, b.y); f >= 0) {
      erase_at(s_.fish, f);
      erase_at(bullets, i);
      o.reward += 1;
    } else if (const int e = find_at(s_.subs, b.x, b.y); e >= 0) {
      erase_at(s_.subs, e);
      erase_at(bullets, i);
      o.reward += 1;
    }
  }

  // divers drift; the sub picks up one it touches while it has room
  for (int i = static_cast<int>(s_.divers.size()) - 1; i >= 0; --i) {
    Mover& d = s_.divers[i];
    if (on_sub(d) && s_.divers_held < kMaxDivers) {
      erase_at(s_.divers, i);
      ++s_.divers_held;
    } else if (d.move_timer == 0) {
      d.move_timer = kDiverMoveInterval;
      d.x += d.rightwards ? 1 : -1;
      if (off_screen(d.x)) {
        erase_at(s_.divers, i);
      } else if (on_sub(d) && s_.divers_held < kMaxDivers) {
        erase_at(s_.divers, i);
        ++s_.divers_held;
      }
    } else {
      --d.move_timer;
    }
  }

  move_enemies(s_.subs, /*shoots=*/true, o);

  // enemy bullets fly one cell a frame and end the game on the sub
  auto& shots = s_.enemy_bullets;
  for (int i = static_cast<int>(shots.size()) - 1; i >= 0; --i) {
    Mover& b = shots[i];
    if (on_sub(b)) o.terminal = true;
    b.x += b.rightwards ? 1 : -1;
    if (off_screen(b.x)) erase_at(shots, i);
    else if (on_sub(b)) o.terminal = true;
  }

  move_enemies(s_.fish, /*shoots=*/false, o);

  if (s_.enemy_spawn_timer > 0) --s_.enemy_spawn_timer;
  if (s_.diver_spawn_timer > 0) --s_.diver_spawn_timer;
  if (s_.shot_timer > 0) --s_.shot_timer;

  // air: it runs out under water; surfacing refills it, but only with a diver on board
  if (s_.oxygen <= 0) o.terminal = true;
  if (s_.sub_y > 0) {
    --s_.oxygen;
    s_.surfaced = false;
  } else if (!s_.surfaced) {
    if (s_.divers_held == 0) o.terminal = true;
    else o.reward += surface();
  }
  return o;
}

void Seaquest::draw(Grid& grid) const {
  grid.set(s_.sub_y, s_.sub_x, sub_front);
  const int back = s_.facing_right ? s_.sub_x - 1 : s_.sub_x + 1;
  if (!off_screen(back)) grid.set(s_.sub_y, back, sub_back);
  const int air = std::max(0, s_.oxygen) * 10 / kMaxOxygen;
  for (int col = 0; col < air; ++col) grid.set(kSize - 1, col, oxygen_gauge);
  for (int col = kSize - 1 - s_.divers_held; col < kSize - 1; ++col) grid.set(kSize - 1, col, diver_gauge);
  for (const Mover& b : s_.friendly_bullets) grid.set(b.y, b.x, friendly_bullet);
  for (const Mover& b : s_.enemy_bullets) grid.set(b.y, b.x, enemy_bullet);
  auto with_trail = [&](const std::vector<Mover>& movers, int channel) {
    for (const Mover& m : movers) {
      grid.set(m.y, m.x, channel);
      const int behind = m.rightwards ? m.x - 1 : m.x + 1;
      if (!off_screen(behind)) grid.set(m.y, behind, trail);
    }
  };
  with_trail(s_.fish, enemy_fish);
  with_trail(s_.subs, enemy_sub);
  with_trail(s_.divers, diver);
}

void Seaquest::save(StateWriter& out) const {
  out.put(s_.sub_x);
  out.put(s_.sub_y);
  out.put(s_.facing_right);
  out.put(s_.oxygen);
  out.put(s_.divers_held);
  for (const auto* list : {&s_.friendly_bullets, &s_.enemy_bullets, &s_.fish, &s_.subs, &s_.divers}) {
    out.put(static_cast<std::int64_t>(list->size()));
    for (const Mover& m : *list) {
      out.put(m.x);
      out.put(m.y);
      out.put(m.rightwards);
      out.put(m.move_timer);
      out.put(m.shot_timer);
    }
  }
  for (int v : {s_.enemy_spawn_speed, s_.enemy_spawn_timer, s_.diver_spawn_timer, s_.move_speed, s_.ramp_index,
                s_.shot_timer})
    out.put(v);
  out.put(s_.surfaced);
}

void Seaquest::load(StateReader& in) {
  State s;
  s.sub_x = in.get(0, kSize - 1);
  s.sub_y = in.get(0, kSize - 2);
  s.facing_right = in.get(0, 1) != 0;
  s.oxygen = in.get(-1, kMaxOxygen);
  s.divers_held = in.get(0, kMaxDivers);
  for (auto* list : {&s.friendly_bullets, &s.enemy_bullets, &s.fish, &s.subs, &s.divers}) {
    const int n = in.get(0, 1 << 16);
    list->reserve(std::max(n, 64));
    for (int i = 0; i < n; ++i) {
      Mover m;
      m.x = in.get(0, kSize - 1);
      m.y = in.get(0, kSize - 1);
      m.rightwards = in.get(0, 1) != 0;
      m.move_timer = in.get(0, kInitMoveInterval);
      m.shot_timer = in.get(0, kEnemyShotInterval);
      list->push_back(m);
    }
  }
  s.enemy_spawn_speed = in.get(1, kInitSpawnSpeed);
  s.enemy_spawn_timer = in.get(0, kInitSpawnSpeed);
  s.diver_spawn_timer = in.get(0, kDiverSpawnSpeed);
  s.move_speed = in.get(1, kInitMoveInterval);
  s.ramp_index = in.get(0, 1 << 30);
  s.shot_timer = in.get(0, kShotCoolDown);
  s.surfaced = in.get(0, 1) != 0;
  s_ = std::move(s);
}

std::span<const Layer> Seaquest::layers() const { return kSeaquestLayers; }

}  // namespace xplore::minatar
