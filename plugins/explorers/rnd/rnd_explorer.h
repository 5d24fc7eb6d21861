// SPDX-License-Identifier: MIT
// rnd-v1: one actor with the learner's noisy greedy action; learner batches get
// r + beta * (RND error of the next observation / running std of the intrinsic return).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "xplore/action_noise.h"
#include "xplore/bonus/rnd.h"
#include "xplore/explorer.h"
#include "xplore/params.h"
#include "xplore/rng.h"

namespace xplore::rnd {

class RndExplorer : public Explorer {
 public:
  struct Config {
    NoiseConfig noise;
    bonus::RndConfig rnd;
    double beta = 0.5;             // intrinsic coefficient: r + beta * bonus
    double gamma_intrinsic = 0.99; // discount of the intrinsic return whose std scales the bonus
    std::size_t batch_size = 0;    // predictor batch; 0 takes the learner's batch size
  };

  // The parameters a manifest may set for this explorer, each bound to its Config field.
  static const ConfigSchema<Config>& config_schema();
  static ParamSchema schema() { return config_schema().schema(); }
  // Reads a Config from parameters already validated against schema().
  static Config config_from(const Params& p) { return config_schema().read(p); }

  // Builds the explorer over the context's learner, spaces and stream.
  RndExplorer(Config config, const ExplorerContext& context);

  int num_actors() const override { return 1; }
  void act(int actor, std::span<const float> obs, std::span<float> action) override;
  void observe(int actor, const TransitionView& t) override;
  void make_batch(std::span<ReplayBuffer* const> streams, Batch& batch) override;
  void update(std::span<ReplayBuffer* const> streams) override;
  void report(Metrics& out) override;
  void save(ArchiveWriter& out) const override;
  void load(const ArchiveReader& in) override;

  // Writes beta-free bonuses error / scale for `rows` next observations (what make_batch
  // multiplies by beta), 0 while the scale is unknown (under two intrinsic returns);
  // trains nothing.
  void bonus(const float* next_obs, std::size_t rows, float* out);
  // The novelty module (networks, normaliser).
  const bonus::RndBonus& rnd() const { return rnd_; }
  // The intrinsic-return statistics that scale the bonus.
  const bonus::IntrinsicReturnScale& return_scale() const { return return_scale_; }
  const Config& config() const { return config_; }

 private:
  Config config_;
  std::size_t obs_dim_, act_dim_;
  ActionNoise noise_;
  bonus::RndBonus rnd_;
  bonus::IntrinsicReturnScale return_scale_;
  Rng sample_rng_;  // the learner's minibatches
  Rng train_rng_;   // the predictor's own minibatches
  Batch train_batch_;
  std::vector<float> bonus_;  // scratch, one per learner batch row
  // statistics since the last report
  RunningAverage bonus_stats_, error_, loss_;  // between reports
};

}  // namespace xplore::rnd
