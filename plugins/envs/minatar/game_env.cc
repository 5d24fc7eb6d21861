// SPDX-License-Identifier: MIT
// GameEnv: the Env protocol around a MinAtar game (sticky actions, episodes, drawing, state).
#include "game_env.h"

#include <algorithm>
#include <cmath>

namespace xplore::minatar {

const ConfigSchema<EnvConfig>& env_config_schema(bool ramping) {
  static const auto make = [](bool with_ramping) {
    ConfigSchema<EnvConfig> s;
    s.add("sticky_action_prob", &EnvConfig::sticky_action_prob,
          "probability that the previous action is repeated in place of the chosen one (MinAtar's 0.1)")
        .range(0.0, 1.0);
    s.add("max_episode_steps", &EnvConfig::max_episode_steps,
          "steps after which the episode is truncated (MinAtar itself has no limit)")
        .at_least(1);
    if (with_ramping)
      s.add("difficulty_ramping", &EnvConfig::difficulty_ramping, "the game speeds up as it goes on, as in MinAtar");
    return s;
  };
  static const ConfigSchema<EnvConfig> schemas[] = {make(false), make(true)};
  return schemas[ramping ? 1 : 0];
}

GameEnv::GameEnv(std::string id, std::unique_ptr<Game> game, EnvConfig config, std::span<const Action> actions)
    : id_(std::move(id)), game_(std::move(game)), config_(config), actions_(actions.begin(), actions.end()),
      grid_(game_->channels()), episode_(id_) {
  if (!(config_.sticky_action_prob >= 0.0 && config_.sticky_action_prob <= 1.0)) {
    throw ParamError("sticky_action_prob", "sticky_action_prob must lie in [0, 1], found " +
                                               std::to_string(config_.sticky_action_prob));
  }
  if (config_.max_episode_steps < 1) {
    throw ParamError("max_episode_steps",
                     "max_episode_steps must be at least 1, found " + std::to_string(config_.max_episode_steps));
  }
  const auto channels = static_cast<std::size_t>(game_->channels());
  spec_.observation = Space::box(kSize * kSize * channels, 0.0f, 1.0f);
  spec_.action = Space::discrete(static_cast<std::int64_t>(actions_.size()));
  spec_.max_episode_steps = config_.max_episode_steps;
  spec_.observation_shape = {kSize, kSize, channels};
}

void GameEnv::reset(std::optional<std::uint64_t> seed, std::span<float> observation) {
  episode_.check_size("observation buffer", observation.size(), spec_.observation.dim());
  // Gymnasium's rule: an explicit seed restarts the stream, none continues it
  if (seed) rng_ = Rng(*seed);
  last_action_ = noop;
  game_->reset(rng_);
  episode_.begin();
  write_observation(observation);
}

StepResult GameEnv::step(std::span<const float> action, std::span<float> observation) {
  episode_.check_step(action, 1, observation, spec_.observation.dim());
  if (!spec_.action.contains(action)) {
    throw EnvUsageError(id_ + ": action must be an integer in [0, " + std::to_string(actions_.size() - 1) +
                        "] (" + spec_.action.describe() + "), found " + std::to_string(action[0]));
  }
  Action chosen = actions_[static_cast<std::size_t>(action[0])];
  // sticky actions: one draw every step, as MinAtar draws one whatever the probability
  if (rng_.uniform() < config_.sticky_action_prob) chosen = last_action_;
  last_action_ = chosen;

  const Outcome o = game_->step(chosen, rng_);
  StepResult r;
  r.reward = static_cast<float>(o.reward);
  r.terminated = o.terminal;
  r.truncated = episode_.count_step(config_.max_episode_steps);
  episode_.end_if(r.terminated || r.truncated);
  write_observation(observation);
  return r;
}

void GameEnv::write_observation(std::span<float> observation) {
  grid_.clear();
  game_->draw(grid_);
  grid_.write(observation);
}

bool GameEnv::save_state(ArchiveWriter& out) const {
  episode_.save(out);
  out.put_rng("rng", rng_);
  out.put_u64("last_action", static_cast<std::uint64_t>(last_action_));
  out.put_u64("channels", static_cast<std::uint64_t>(game_->channels()));
  StateWriter w;
  game_->save(w);
  out.put_u64("game_words", w.words().size());
  out.put_u64s("game", w.words());
  return true;
}

void GameEnv::load_state(const ArchiveReader& in) {
  // read everything before changing anything, so a bad archive leaves the env as it was
  EpisodeGuard episode = episode_;
  episode.load(in);
  const std::uint64_t last_action = in.get_u64("last_action");
  if (in.get_u64("channels") != static_cast<std::uint64_t>(game_->channels()) || last_action >= kNumActions) {
    throw ArchiveError(id_ + ": the saved state is not a state of this game");
  }
  std::vector<std::uint64_t> words(in.get_u64("game_words"));
  in.get_u64s("game", words);
  StateReader reader(std::move(words));
  game_->load(reader);
  if (!reader.done()) throw ArchiveError(id_ + ": saved game state is longer than expected");
  in.get_rng("rng", rng_);
  episode_ = std::move(episode);
  last_action_ = static_cast<Action>(last_action);
}

bool GameEnv::render(int width, int height, Frame& frame) {
  // square cells, rounded to the nearest size that fits the smaller side
  const int side = std::max(1, std::min(width, height));
  const int cell = std::max(1, static_cast<int>(std::lround(side / static_cast<double>(kSize))));
  frame.width = frame.height = cell * kSize;
  frame.rgb.assign(static_cast<std::size_t>(frame.width) * frame.height * 3, 0);

  // a dark background, with thin grid lines once cells are big enough to show them
  static constexpr std::array<std::uint8_t, 3> kBackground = {14, 14, 22};
  static constexpr std::array<std::uint8_t, 3> kGridLine = {30, 30, 42};
  const bool lines = cell >= 4;
  Grid grid(game_->channels());
  game_->draw(grid);
  const auto layers = game_->layers();
  for (int row = 0; row < kSize; ++row) {
    for (int col = 0; col < kSize; ++col) {
      const std::array<std::uint8_t, 3>* colour = &kBackground;
      for (const Layer& l : layers) {
        if (grid.at(row, col, l.channel)) colour = &l.rgb;
      }
      for (int y = 0; y < cell; ++y) {
        for (int x = 0; x < cell; ++x) {
          const bool edge = lines && (x == cell - 1 || y == cell - 1);
          const std::array<std::uint8_t, 3>& c = edge ? kGridLine : *colour;
          std::uint8_t* px = &frame.rgb[(static_cast<std::size_t>(row * cell + y) * frame.width + col * cell + x) * 3];
          px[0] = c[0];
          px[1] = c[1];
          px[2] = c[2];
        }
      }
    }
  }
  return true;
}

}  // namespace xplore::minatar
