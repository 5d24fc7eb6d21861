// The trainer loop: actors gather, the explorer mixes and shapes, the learner trains,
// evaluation runs on separate envs and writes one metrics row each time.
#pragma once

#include <string>
#include <vector>

#include "experiment.h"
#include "run_store.h"

namespace xplore::kernel {

// One evaluation of one policy: mean and std of returns, success rate (NaN if the env
// reports none).
struct EvalResult {
  double mean_return = 0, std_return = 0, success_rate = 0;
};

struct TrainSummary {
  std::int64_t steps = 0;
  double wall_seconds = 0;
  std::vector<std::pair<std::string, EvalResult>> final_eval;  // "learner", then explorer policies
};

// Runs the whole budget. Exceptions from components carry their names (ComponentError).
TrainSummary train(Experiment& x, RunStore& store);

}  // namespace xplore::kernel
