// SPDX-License-Identifier: MIT
// minatar/Freeway-v0: MinAtar's Freeway rules (Young and Tian, 2019), written from the paper's description.
#include "freeway.h"

#include <algorithm>
#include <cstdlib>

namespace xplore::minatar {
namespace {

constexpr Layer kFreewayLayers[] = {
    {Freeway::speed5, {70, 70, 150}},   {Freeway::speed4, {70, 110, 170}}, {Freeway::speed3, {70, 150, 170}},
    {Freeway::speed2, {90, 170, 130}},  {Freeway::speed1, {130, 190, 90}}, {Freeway::car, {220, 80, 70}},
    {Freeway::chicken, {250, 230, 90}},
};

}  // namespace

Freeway::Freeway() {
  for (int i = 0; i < kCars; ++i) s_.cars[i].row = i + 1;
}

void Freeway::randomize_cars(Rng& rng, bool place) {
  // every car gets a speed in 1..5 and a random direction
  std::array<int, kCars> speeds{};
  for (int& v : speeds) v = 1 + static_cast<int>(rng.integer(5));
  for (int& v : speeds) v *= rng.integer(2) == 0 ? -1 : 1;
  for (int i = 0; i < kCars; ++i) {
    Car& c = s_.cars[i];
    if (place) {
      c.x = 0;
      c.row = i + 1;
    }
    c.timer = std::abs(speeds[i]);
    c.speed = speeds[i];
  }
}

void Freeway::reset(Rng& rng) {
  s_ = State{};
  randomize_cars(rng, /*place=*/true);
}

Outcome Freeway::step(Action a, Rng& rng) {
  Outcome o;
  if (a == up && s_.move_timer == 0) {
    s_.move_timer = kPlayerSpeed;
    s_.chicken_y = std::max(0, s_.chicken_y - 1);
  } else if (a == down && s_.move_timer == 0) {
    s_.move_timer = kPlayerSpeed;
    s_.chicken_y = std::min(kSize - 1, s_.chicken_y + 1);
  }

  // across: +1, back to the bottom, and new car speeds
  if (s_.chicken_y == 0) {
    o.reward += 1;
    randomize_cars(rng, /*place=*/false);
    s_.chicken_y = kSize - 1;
  }

  // cars move and wrap around; a car on the chicken's cell sends it back to the bottom
  for (Car& c : s_.cars) {
    if (c.x == kChickenColumn && c.row == s_.chicken_y) s_.chicken_y = kSize - 1;
    if (c.timer == 0) {
      c.timer = std::abs(c.speed);
      c.x += c.speed > 0 ? 1 : -1;
      if (c.x < 0) c.x = kSize - 1;
      else if (c.x > kSize - 1) c.x = 0;
      if (c.x == kChickenColumn && c.row == s_.chicken_y) s_.chicken_y = kSize - 1;
    } else {
      --c.timer;
    }
  }

  if (s_.move_timer > 0) --s_.move_timer;
  --s_.time_left;
  o.terminal = s_.time_left < 0;
  return o;
}

void Freeway::draw(Grid& grid) const {
  grid.set(s_.chicken_y, kChickenColumn, chicken);
  for (const Car& c : s_.cars) {
    grid.set(c.row, c.x, car);
    // the trail sits behind the car (wrapping like the car does); its channel gives the speed
    int back = c.speed > 0 ? c.x - 1 : c.x + 1;
    if (back < 0) back = kSize - 1;
    else if (back > kSize - 1) back = 0;
    grid.set(c.row, back, speed1 + std::abs(c.speed) - 1);
  }
}

void Freeway::save(StateWriter& out) const {
  for (const Car& c : s_.cars) {
    out.put(c.x);
    out.put(c.row);
    out.put(c.timer);
    out.put(c.speed);
  }
  out.put(s_.chicken_y);
  out.put(s_.move_timer);
  out.put(s_.time_left);
}

void Freeway::load(StateReader& in) {
  State s;
  for (Car& c : s.cars) {
    c.x = in.get(0, kSize - 1);
    c.row = in.get(0, kSize - 1);
    c.timer = in.get(0, 5);
    c.speed = in.get(-5, 5);
    if (c.speed == 0) throw ArchiveError("minatar: a saved Freeway car has speed 0");
  }
  s.chicken_y = in.get(0, kSize - 1);
  s.move_timer = in.get(0, kPlayerSpeed);
  s.time_left = in.get(-1, kTimeLimit);
  s_ = s;
}

std::span<const Layer> Freeway::layers() const { return kFreewayLayers; }

}  // namespace xplore::minatar
