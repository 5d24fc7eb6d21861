// SPDX-License-Identifier: MIT
// Shared pieces of the MinAtar games: the 10x10 channel grid, the Game interface, and
// GameEnv, which wraps a Game as an xplore Env (sticky actions, episodes, drawing, state).
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "xplore/config_schema.h"
#include "xplore/archive.h"
#include "xplore/env.h"
#include "xplore/episode_guard.h"
#include "xplore/params.h"
#include "xplore/rng.h"

namespace xplore::minatar {

// Every game is played on a kSize x kSize grid.
inline constexpr int kSize = 10;

// MinAtar's full action set, the same six actions in every game.
enum Action : int { noop = 0, left = 1, up = 2, right = 3, down = 4, fire = 5 };
inline constexpr int kNumActions = 6;

// A binary image of kSize x kSize cells with `channels` channels, channels last.
class Grid {
 public:
  // Creates an empty grid.
  explicit Grid(int channels) : channels_(channels), cells_(static_cast<std::size_t>(kSize * kSize * channels), 0) {}

  // Clears every cell of every channel.
  void clear() { std::fill(cells_.begin(), cells_.end(), std::uint8_t{0}); }
  // Turns on `channel` at (row, col); both must lie on the grid.
  void set(int row, int col, int channel) { cells_[index(row, col, channel)] = 1; }
  // Whether `channel` is on at (row, col).
  bool at(int row, int col, int channel) const { return cells_[index(row, col, channel)] != 0; }
  // The number of channels.
  int channels() const { return channels_; }
  // Writes the grid as floats 0 or 1 in (row, col, channel) order.
  void write(std::span<float> out) const {
    for (std::size_t i = 0; i < cells_.size(); ++i) out[i] = static_cast<float>(cells_[i]);
  }

 private:
  std::size_t index(int row, int col, int channel) const {
    return (static_cast<std::size_t>(row) * kSize + static_cast<std::size_t>(col)) * channels_ + channel;
  }
  int channels_;
  std::vector<std::uint8_t> cells_;
};

// A flat list of integers that a game's state is saved into and restored from.
class StateWriter {
 public:
  // Appends one value.
  void put(std::int64_t v) { words_.push_back(static_cast<std::uint64_t>(v)); }
  const std::vector<std::uint64_t>& words() const { return words_; }

 private:
  std::vector<std::uint64_t> words_;
};

class StateReader {
 public:
  explicit StateReader(std::vector<std::uint64_t> words) : words_(std::move(words)) {}
  // The next value; throws ArchiveError past the end.
  std::int64_t get() {
    if (next_ >= words_.size()) throw ArchiveError("minatar: saved game state is shorter than expected");
    return static_cast<std::int64_t>(words_[next_++]);
  }
  // The next value, which must lie in [low, high]; throws ArchiveError otherwise.
  int get(int low, int high) {
    const std::int64_t v = get();
    if (v < low || v > high) {
      throw ArchiveError("minatar: saved game state holds " + std::to_string(v) + " where a value in [" +
                         std::to_string(low) + ", " + std::to_string(high) + "] was expected");
    }
    return static_cast<int>(v);
  }
  bool done() const { return next_ == words_.size(); }

 private:
  std::vector<std::uint64_t> words_;
  std::size_t next_ = 0;
};

// How one channel is drawn: rendering paints layers in order, so later ones cover earlier.
struct Layer {
  int channel;
  std::array<std::uint8_t, 3> rgb;
};

// What one frame of a game gave.
struct Outcome {
  int reward = 0;
  bool terminal = false;
};

// The rules of one MinAtar game. A game draws its randomness from the stream it is given,
// so the env that owns the stream can seed, save and restore it.
class Game {
 public:
  virtual ~Game() = default;
  // Number of channels of the game's grid.
  virtual int channels() const = 0;
  // Puts the game in its start state.
  virtual void reset(Rng& rng) = 0;
  // Plays one frame with the (already sticky-resolved) action.
  virtual Outcome step(Action a, Rng& rng) = 0;
  // Draws the state into `grid` (cleared by the caller).
  virtual void draw(Grid& grid) const = 0;
  // The whole game state, as integers, and its restoration.
  virtual void save(StateWriter& out) const = 0;
  virtual void load(StateReader& in) = 0;
  // The channels' colours, back to front.
  virtual std::span<const Layer> layers() const = 0;
};

// Settings every MinAtar env shares.
struct EnvConfig {
  double sticky_action_prob = 0.1;  // chance that the previous action repeats instead
  int max_episode_steps = 10000;    // truncation limit
  bool difficulty_ramping = true;   // read only by the games that ramp
};

// The parameters of a MinAtar env, bound to EnvConfig's fields; `ramping` adds
// difficulty_ramping (the games without it keep its default, unread).
const ConfigSchema<EnvConfig>& env_config_schema(bool ramping);

// MinAtar's minimal action sets (its Environment.minimal_action_set()): the -v1 ids' actions.
inline constexpr Action kBreakoutActions[] = {noop, left, right};
inline constexpr Action kFreewayActions[] = {noop, up, down};
inline constexpr Action kAsterixActions[] = {noop, left, up, right, down};
inline constexpr Action kSeaquestActions[] = {noop, left, up, right, down, fire};
inline constexpr Action kSpaceInvadersActions[] = {noop, left, right, fire};
inline constexpr Action kAllActions[] = {noop, left, up, right, down, fire};

// A Game as an xplore Env: Discrete(k) actions (index i plays actions[i]: the full six for
// -v0, a minimal set for -v1), a Box(10*10*C, [0, 1]) observation with image shape
// (10, 10, C), sticky actions, truncation, rendering and exact save/load.
class GameEnv : public Env {
 public:
  // Takes ownership of `game`; `id` names the env in messages.
  GameEnv(std::string id, std::unique_ptr<Game> game, EnvConfig config,
          std::span<const Action> actions = kAllActions);

  const EnvSpec& spec() const override { return spec_; }
  void reset(std::optional<std::uint64_t> seed, std::span<float> observation) override;
  StepResult step(std::span<const float> action, std::span<float> observation) override;
  bool save_state(ArchiveWriter& out) const override;
  void load_state(const ArchiveReader& in) override;
  // Cells of about min(width, height) / 10 pixels, so the frame is square.
  bool render(int width, int height, Frame& frame) override;

  // The game, for tests and tools that script situations.
  Game& game() { return *game_; }
  const Game& game() const { return *game_; }
  // The action the last step actually played (after stickiness); noop after reset.
  Action last_action() const { return last_action_; }
  // Steps taken in the current episode.
  int steps() const { return episode_.steps(); }

 private:
  void write_observation(std::span<float> observation);

  std::string id_;
  std::unique_ptr<Game> game_;
  EnvConfig config_;
  std::vector<Action> actions_;
  EnvSpec spec_;
  Grid grid_;
  Rng rng_{0};
  Action last_action_ = noop;
  EpisodeGuard episode_;
};

}  // namespace xplore::minatar
