// SPDX-License-Identifier: MIT
// The trainer loop: actors gather, the explorer mixes and shapes, the learner trains,
// evaluation runs on separate envs and writes one metrics row each time; checkpoints
// hold everything needed to continue exactly.
#pragma once

#include <chrono>
#include <functional>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "experiment.h"
#include "run_store.h"

namespace xplore::kernel {

// One evaluation of one policy: mean and std of returns, success rate (NaN if the env
// reports none).
struct EvalResult {
  double mean_return = 0, std_return = 0, success_rate = 0;
  std::vector<double> measures;  // the env's episode measures, each averaged over the episodes
};

struct TrainSummary {
  std::int64_t steps = 0;
  double wall_seconds = 0;
  std::vector<std::pair<std::string, EvalResult>> final_eval;  // "learner", then explorer policies
};

class Trainer {
 public:
  Trainer(Experiment& x, RunStore& store);

  // Restores a checkpoint written by this trainer's kind of run; afterwards run() goes on
  // from the checkpoint's step.
  void restore(const std::filesystem::path& checkpoint);

  // Runs to the end of the budget. Exceptions from components carry their names.
  TrainSummary run();

  std::int64_t step() const { return step_; }

  // Called at the end of every iteration's acting and training, before its evaluation
  // and checkpoint, with the iteration's step (tests count allocations across it).
  void on_iteration(std::function<void(std::int64_t step)> hook) { on_iteration_ = std::move(hook); }

 private:
  struct Actor {
    Env* env = nullptr;
    ReplayBuffer* stream = nullptr;
    std::vector<float> obs, next_obs, action;
    double episode_return = 0;
    std::int64_t episode_steps = 0;
    std::uint64_t episode_index = 0;  // episodes started; seeds the next reset
    std::vector<RunningAverage> measures;  // the env's episode measures since the last row
  };

  TrainSummary run_loop();
  void reset_actor(std::size_t i);
  void act_and_store(std::size_t i);
  // Appends a metrics row; with `with_eval` false (trainer.eval_every = 0) no evaluation
  // episode runs and the evaluation columns are left empty.
  void evaluate_and_record(bool with_eval = true);
  EvalResult evaluate(const std::function<void(std::span<const float>, std::span<float>)>& policy);
  // Adds the episode measures of actor i's episode that has just ended to its averages.
  void record_measures(std::size_t i);
  // The env's measures of the episode it has just played, or "" when all are finite (a
  // non-finite one is named, as "measure x_max nan"); `who` names the instance in errors.
  std::string read_measures(Env& env, const std::string& who, std::vector<double>& out);
  bool can_checkpoint_now() const;
  void write_checkpoint();
  void print_progress();

  Experiment& x_;
  RunStore& store_;
  std::vector<Actor> actors_;
  std::vector<ReplayBuffer*> streams_;
  Batch batch_;
  Rng warmup_rng_;
  std::int64_t step_ = 0;
  std::int64_t episodes_ = 0;      // finished training episodes of actor 0
  std::int64_t env_episodes_ = 0;  // ... of every actor
  std::int64_t skipped_episodes_ = 0;  // trainer.on_nan = "skip-episode": not checkpointed, logged
  static constexpr std::size_t kRecentReturns = 10;  // train_return is their mean
  std::vector<double> recent_returns_;  // reserved for kRecentReturns
  std::vector<double> measure_values_;  // one episode's measures, scratch
  std::int64_t next_checkpoint_ = 0;
  double wall_before_ = 0;  // wall seconds of earlier sessions of this run
  std::chrono::steady_clock::time_point start_, last_progress_;
  std::int64_t last_progress_step_ = 0;
  std::string last_eval_ = "-";
  TrainSummary summary_;
  bool tty_ = false;
  std::function<void(std::int64_t)> on_iteration_;
};

// The newest checkpoint of a run folder that reads back, trying older ones when the
// newest is corrupt (each refusal is reported on stderr). Empty when there is none.
std::optional<std::filesystem::path> latest_checkpoint(const std::filesystem::path& run_dir);

// The reset seed of evaluation episode k: the same at every evaluation of a run, and the
// same for `xplore render`, so a rendered episode is the evaluated one.
std::uint64_t evaluation_seed(const Rng& root, std::int64_t k);

// The step a checkpoint was written at (the file must be a readable checkpoint).
std::int64_t checkpoint_step(const std::filesystem::path& checkpoint);

}  // namespace xplore::kernel
