// SPDX-License-Identifier: MIT
// classic/DeepSea-v0: bsuite's deep-exploration grid, where only always going right pays.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "env_state.h"
#include "xplore/config_schema.h"
#include "xplore/env.h"
#include "xplore/params.h"
#include "xplore/rng.h"

namespace xplore::classic {

class DeepSea : public Env {
 public:
  // How the meaning of the two actions is drawn from mapping_seed.
  enum class Mapping {
    column,  // one draw per column: the same action means "right" on every row of a column
    cell,    // one draw per cell, as bsuite's DeepSea does
    fixed,   // action 1 is "right" everywhere (bsuite's randomize_actions = False)
  };

  struct Config {
    int size = 10;
    std::uint64_t mapping_seed = 0;
    Mapping mapping = Mapping::column;
    double move_cost = 0.01;  // unscaled; each move right costs move_cost / size
    bool deterministic = true;  // false: bsuite's stochastic variant (windy rights, noisy ends)
  };

  static constexpr double kGoalReward = 1.0;

  // The parameters a manifest may set for this env, each bound to its Config field.
  static const ConfigSchema<Config>& config_schema();
  static ParamSchema schema() { return config_schema().schema(); }
  // Reads a Config from parameters already validated against schema().
  static Config config_from(const Params& p) { return config_schema().read(p); }

  // Builds the env and draws its action mapping; reset seeds never change the mapping.
  explicit DeepSea(Config config);

  const EnvSpec& spec() const override { return spec_; }
  void reset(std::optional<std::uint64_t> seed, std::span<float> observation) override;
  StepResult step(std::span<const float> action, std::span<float> observation) override;

  // The action index (0 or 1) that moves right from cell (row, column).
  int right_action(int row, int column) const;
  // The grid's side N.
  int size() const { return config_.size; }
  // The agent's row (N once the episode has ended).
  int row() const { return row_; }
  // The agent's column.
  int column() const { return column_; }

  // Mid-episode state for exact checkpoints.
  bool save_state(ArchiveWriter& out) const override {
    save_env_state(out, rng_, episode_,
                   {{"row", row_}, {"column", column_}, {"reached_goal", reached_goal_ ? 1.0 : 0.0}});
    return true;
  }
  void load_state(const ArchiveReader& in) override {
    double row = 0, column = 0, reached_goal = 0;
    load_env_state(in, rng_, episode_, {{"row", &row}, {"column", &column}, {"reached_goal", &reached_goal}});
    row_ = static_cast<int>(row);
    column_ = static_cast<int>(column);
    reached_goal_ = reached_goal != 0;
  }

 private:
  void write_observation(std::span<float> observation) const;

  Config config_;
  EnvSpec spec_;
  std::vector<std::uint8_t> right_;  // per column or per cell, the action index meaning "right"
  Rng rng_{0};                       // reseeded by reset; only the stochastic variant draws from it
  EpisodeGuard episode_{"classic/DeepSea-v0"};
  int row_ = 0;
  int column_ = 0;
  bool reached_goal_ = false;
};

}  // namespace xplore::classic
