// SPDX-License-Identifier: MIT
// dora-v1: one actor with the learner's noisy greedy action; learner batches get
// r + beta / sqrt(-ln E(s, a) + 0.01), E the E-values of DORA (Fox et al., 2018).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "xplore/action_noise.h"
#include "xplore/explorer.h"
#include "xplore/nn/mlp.h"
#include "xplore/nn/optim.h"
#include "xplore/params.h"
#include "xplore/rng.h"
#include "xplore/stats.h"

namespace xplore::dora {

// The (s, a, s', a', terminal) tuples E is trained on, paired from consecutive
// transitions of one episode. A ring of fixed capacity whose storage grows as it fills.
class SarsaMemory {
 public:
  SarsaMemory() = default;
  SarsaMemory(std::size_t capacity, std::size_t obs_dim, std::size_t act_dim);

  // Stores one tuple, overwriting the oldest once full.
  void add(const float* obs, const float* action, const float* next_obs, const float* next_action, bool terminal);
  // Copies tuple i into the given rows (obs_dim, act_dim, obs_dim, act_dim floats and one flag).
  void get(std::size_t i, float* obs, float* action, float* next_obs, float* next_action, float* terminal) const;

  std::size_t size() const { return size_; }
  std::size_t capacity() const { return capacity_; }

  void save(ArchiveWriter& out, std::string_view name) const;
  // Restores what save() wrote; throws ArchiveError when capacity or shapes differ.
  void load(const ArchiveReader& in, std::string_view name);

 private:
  std::size_t capacity_ = 0, obs_dim_ = 0, act_dim_ = 0;
  std::size_t size_ = 0, next_ = 0;
  std::vector<float> obs_, action_, next_obs_, next_action_, terminal_;
};

class DoraExplorer : public Explorer {
 public:
  struct Config {
    NoiseConfig noise;
    double beta = 0.05;          // bonus = beta / sqrt(-ln E + 0.01)
    double gamma_e = 0.99;       // E(s, a) <- gamma_e E'(s', a')
    int hidden = 256;            // units per hidden layer of the E network
    int layers = 2;              // hidden layers
    double lr = 1e-4;            // Adam learning rate of the E network
    double tau = 0.005;          // soft update of the target E network (1: no target network)
    double e_init = 0.99;        // sigmoid(output bias) at the start: E starts near 1
    bool normalize_obs = true;   // feed E running-mean/std normalised observations
    double obs_clip = 5.0;       // clip of the normalised observations
    std::size_t memory = 1000000;  // capacity of the SARSA memory
    std::size_t batch_size = 0;  // rows of each E step; 0 takes the learner's batch size
  };

  // The parameters a manifest may set for this explorer, each bound to its Config field.
  static const ConfigSchema<Config>& config_schema();
  static ParamSchema schema() { return config_schema().schema(); }
  // Reads a Config from parameters already validated against schema().
  static Config config_from(const Params& p) { return config_schema().read(p); }

  // Builds the explorer over the context's learner, spaces and stream.
  DoraExplorer(Config config, const ExplorerContext& context);

  int num_actors() const override { return 1; }
  void act(int actor, std::span<const float> obs, std::span<float> action) override;
  void observe(int actor, const TransitionView& t) override;
  void make_batch(std::span<ReplayBuffer* const> streams, Batch& batch) override;
  void update(std::span<ReplayBuffer* const> streams) override;
  void report(Metrics& out) override;
  void save(ArchiveWriter& out) const override;
  void load(const ArchiveReader& in) override;

  // Writes E(s, a) in (0, 1) of the online network for `rows` observations and actions.
  void e_values(const float* obs, const float* action, std::size_t rows, float* out);
  // Writes the bonus beta / sqrt(-ln E(s, a) + 0.01) for `rows` observations and actions.
  void bonus(const float* obs, const float* action, std::size_t rows, float* out);
  // The bonus for a given E-value, computed from its logit z as -ln E = log(1 + exp(-z)).
  static double bonus_from_logit(double z, double beta);
  // The SARSA tuples gathered so far.
  const SarsaMemory& memory() const { return memory_; }
  // E steps taken so far.
  std::uint64_t train_steps() const { return adam_.steps(); }
  const Config& config() const { return config_; }

 private:
  // rows of [normalised obs, encoded action] into out (rows x input_dim_)
  void encode(const float* obs, const float* action, std::size_t rows, float* out) const;

  Config config_;
  std::size_t obs_dim_, act_dim_, input_dim_;
  Space action_space_;
  bool discrete_;
  ActionNoise noise_;
  nn::Mlp e_net_, e_target_;  // output: the logit of E
  nn::Adam adam_;
  RunningMeanStd obs_stats_;
  SarsaMemory memory_;
  Rng sample_rng_;  // the learner's minibatches
  Rng train_rng_;   // E's own minibatches
  // the last transition, waiting for the next action of its episode
  bool pending_ = false;
  std::vector<float> pending_obs_, pending_action_, pending_next_obs_;
  // scratch
  std::vector<float> obs_rows_, act_rows_, next_obs_rows_, next_act_rows_, terminal_rows_;
  std::vector<float> input_, next_input_, target_, grad_, values_;
  // statistics since the last report
  RunningAverage bonus_stats_, e_, loss_, target_mean_;  // between reports (target_mean_: E's training targets)
};

}  // namespace xplore::dora
