// SPDX-License-Identifier: MIT
// Random network distillation (Burda et al., 2018) as a reusable novelty module: the
// error of a trained predictor against a fixed random network, over normalised
// observations, and the running scale RND divides that error by.
//
//   xplore::bonus::RndBonus rnd(obs_dim, xplore::bonus::RndConfig{}, rng.derive("rnd"));
//   rnd.observe(next_obs);                    // every transition: the observation normaliser
//   rnd.error(batch_next_obs, rows, errors);  // novelty per row (no training)
//   rnd.train(train_next_obs, rows);          // one predictor step
//
// Neither class allocates once its buffers have grown to the largest batch seen.
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "xplore/archive.h"
#include "xplore/config_schema.h"
#include "xplore/nn/mlp.h"
#include "xplore/nn/optim.h"
#include "xplore/pimpl.h"
#include "xplore/rng.h"
#include "xplore/stats.h"

namespace xplore::bonus {

// Sizes and rates of the two networks. Target and predictor share one shape:
// obs_dim -> hidden (x layers, ReLU) -> output (identity).
struct RndConfig {
  int hidden = 256;        // units per hidden layer (RND's 2x256 predictor)
  int layers = 2;          // hidden layers, at least 1
  int output = 512;        // width of the embedding both networks output (RND's 512)
  float lr = 1e-4f;        // Adam learning rate of the predictor (RND's 1e-4)
  float obs_clip = 5.0f;   // normalised observations are clipped to [-obs_clip, obs_clip]
  int threads = 1;         // threads for both networks' matrix products (the run's budget)
};

// RND's settings as manifest parameters bound to RndConfig's fields, each named `prefix`
// and the field (prefix "rnd_": rnd_hidden, rnd_layers, rnd_output, rnd_lr, rnd_obs_clip);
// threads is the run's budget, not a parameter. An explorer includes them in its own.
ConfigSchema<RndConfig> rnd_config_schema(const std::string& prefix);

// A fixed random target network, a trained predictor, and the running mean and std that
// normalise their input. Both networks start with He-uniform weights (the role of RND's
// orthogonal sqrt(2) initialisation: the target's output keeps an O(1) scale) and small
// uniform biases; the target and predictor draw from the sub-streams "target" and
// "predictor".
class RndBonus {
 public:
  // Builds both networks for observations of obs_dim floats; throws std::invalid_argument
  // for a config with non-positive sizes, rate or clip.
  RndBonus(std::size_t obs_dim, const RndConfig& config, Rng rng);
  XPLORE_PIMPL_MEMBERS(RndBonus);

  // Adds one observation to the running mean and std that normalise the networks' input.
  void observe(std::span<const float> obs);
  // Adds `rows` observations (row-major) to the running mean and std.
  void observe(const float* obs, std::size_t rows);

  // Writes clip((obs - mean) / (std + 1e-8), -obs_clip, obs_clip) for `rows` observations.
  void normalize(const float* obs, std::size_t rows, float* out) const;

  // Writes, per row, the mean over the output of (predictor - target)^2 on the normalised
  // observation: RND's raw novelty. Trains nothing.
  void error(const float* obs, std::size_t rows, float* out);

  // One Adam step of the predictor on `rows` observations; returns the loss before the
  // step (the mean of error() over the rows).
  float train(const float* obs, std::size_t rows);

  std::size_t obs_dim() const;
  const RndConfig& config() const;
  // The running statistics of the observations seen by observe().
  const RunningMeanStd& obs_stats() const;
  // The fixed random network.
  const nn::Mlp& target() const;
  // The trained network.
  const nn::Mlp& predictor() const;
  // Predictor steps taken so far.
  std::uint64_t train_steps() const;

  // Writes both networks, the optimiser moments and the normaliser under the writer's scope.
  void save(ArchiveWriter& out) const;
  // Restores what save() wrote; throws ArchiveError when the shapes differ from this one's.
  void load(const ArchiveReader& in);

 private:
  // normalises rows into input_ and runs both networks; returns predictor - target in diff_
  void run(const float* obs, std::size_t rows);

  struct Impl;  // both networks, the optimiser, the normaliser and scratch (src/bonus/rnd.cc)
  Pimpl<Impl> impl_;
};

// RND's reward normalisation: a discounted intrinsic return per actor,
// R <- gamma R + r, reset to 0 at the end of each episode, and the running std of every
// R it has taken. Dividing an intrinsic reward by scale() keeps it on a steady scale
// whatever the size of the raw prediction errors.
class IntrinsicReturnScale {
 public:
  IntrinsicReturnScale();
  XPLORE_PIMPL_MEMBERS(IntrinsicReturnScale);
  // One accumulator for each of `actors` actors, with discount gamma in [0, 1].
  IntrinsicReturnScale(int actors, double gamma);

  // Folds one intrinsic reward into actor's return, adds the new return to the running
  // statistics, then resets the return when the episode ended with this step.
  void add(int actor, double reward, bool episode_end);
  // The running std of the returns plus 1e-8; 1 until two returns have been seen.
  double scale() const;
  // The running std of the returns (0 until two have been seen).
  double stddev() const;
  // The discounted return actor `actor` has accumulated in its current episode.
  double current_return(int actor) const;
  // Returns folded in so far.
  double count() const;

  // Writes the per-actor returns and the statistics under "name/".
  void save(ArchiveWriter& out, std::string_view name) const;
  // Restores what save() wrote; the actor count must match.
  void load(const ArchiveReader& in, std::string_view name);

 private:
  struct Impl;  // gamma, the per-actor returns and their statistics (src/bonus/rnd.cc)
  Pimpl<Impl> impl_;
};

}  // namespace xplore::bonus
