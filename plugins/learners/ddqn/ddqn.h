// SPDX-License-Identifier: MIT
// ddqn-v1: dueling double DQN for Discrete action spaces, over dense layers (with a
// convolution in front for image observations), with Dopamine's DQN settings as defaults
// (Huber loss, centred RMSProp, periodic target copies).
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "q_network.h"
#include "xplore/config_schema.h"
#include "xplore/learner.h"
#include "xplore/nn/optim.h"
#include "xplore/params.h"

namespace xplore::ddqn {

// The component id this learner registers under.
inline constexpr const char* kComponentId = "ddqn-v1";

enum class OptimizerKind { rmsprop, adam };

// Every setting of the learner, read once from validated parameters.
struct Config {
  int hidden = 512;
  int layers = 1;
  int head_hidden = 0;
  bool dueling = true;
  int conv_filters = 16;  // image observations only: the convolution in front of the trunk
  int conv_kernel = 3;
  int conv_stride = 1;
  bool double_q = true;
  float gamma = 0.99f;
  float lr = 2.5e-4f;
  OptimizerKind optimizer = OptimizerKind::rmsprop;
  float rmsprop_decay = 0.95f;
  float rmsprop_eps = 1e-5f;
  bool rmsprop_centered = true;
  float adam_eps = 1e-8f;
  std::int64_t target_update = 2000;
  float huber_delta = 1.0f;
  float grad_clip = 0.0f;  // 0: no clipping
};

// The parameter schema of ddqn-v1, each parameter bound to its Config field (whose
// initialiser is the default) with its bounds and documentation.
const ConfigSchema<Config>& config_schema();
inline ParamSchema make_schema() { return config_schema().schema(); }
inline Config config_from_params(const Params& params) { return config_schema().read(params); }

// The factory registered for ddqn-v1; throws std::invalid_argument for a Box action space,
// an observation space it cannot read, or an image too small for the convolution.
std::unique_ptr<Learner> make_learner(const Params& params, const LearnerContext& ctx);

// One optimiser over one network block: Adam or RMSProp, as the config says.
class BlockOptimizer {
 public:
  BlockOptimizer() = default;
  // Sized for `num_params` parameters with the config's optimiser settings.
  BlockOptimizer(std::size_t num_params, const Config& config);
  // One step of the chosen optimiser.
  void step(std::span<float> params, std::span<const float> grads);
  // Writes the chosen optimiser's state under `name`.
  void save(ArchiveWriter& out, std::string_view name) const;
  // Restores what save() wrote.
  void load(const ArchiveReader& in, std::string_view name);

 private:
  OptimizerKind kind_ = OptimizerKind::rmsprop;
  nn::Adam adam_;
  nn::RmsProp rmsprop_;
};

class Ddqn final : public Learner {
 public:
  // Builds the online network from the context's RNG stream and its target as a copy;
  // with ctx.spec.observation_shape set, both start with a convolution.
  Ddqn(const Config& config, const LearnerContext& ctx);
  Ddqn(const Ddqn&) = delete;
  Ddqn& operator=(const Ddqn&) = delete;

  // Writes argmax_a Q(obs, a) as a float (lowest index on ties); behaviour is the same,
  // explorers add the randomness.
  void act(std::span<const float> obs, ActMode mode, std::span<float> action) override;
  // One gradient step of the Huber loss on Q(s, a) against the (double) DQN target; every
  // target_update calls the target network becomes a copy of the online one.
  void update(const Batch& batch) override;
  // Signed Q(s, a) - y per sample, y the same target update() regresses to.
  void td_error(const Batch& batch, std::span<float> out) override;
  // Adds loss and q_mean averaged since the last report (NaN where no update ran); then
  // resets the averages.
  void report(Metrics& out) override;
  // Writes both networks, optimiser state, the update counter and the metric averages.
  void save(ArchiveWriter& out) const override;
  // Restores everything save() wrote; throws ArchiveError on a mismatch of trunk (conv or
  // dense), head, optimiser or sizes.
  void load(const ArchiveReader& in) override;

  // Read access for tests and diagnostics.
  const QNetwork& online() const { return online_; }
  const QNetwork& target() const { return target_; }
  const Config& config() const { return config_; }
  std::uint64_t num_updates() const { return updates_; }

 private:
  void check_batch(const Batch& batch, const char* what) const;
  void reserve_rows(int rows);
  // y = r + gamma (1 - terminated) Q'(s', a'), a' from the online (double) or target network.
  void compute_targets(const Batch& batch);
  // The batch's action indices into actions_; throws std::invalid_argument for a bad one.
  void read_actions(const Batch& batch, const char* what);

  Config config_;
  int obs_dim_ = 0, num_actions_ = 0;
  QNetwork online_, target_;
  std::vector<BlockOptimizer> optimizers_;  // one per parameter group of online_
  std::uint64_t updates_ = 0;
  RunningAverage loss_, q_mean_;

  // scratch, sized to the largest batch seen and reused
  std::vector<int> actions_;     // rows, the batch's action indices
  std::vector<int> next_best_;   // rows, argmax_a Q_online(s', a) (double DQN)
  std::vector<float> y_;         // rows, the TD targets
  std::vector<float> dq_;        // rows x actions, dL/dQ
};

}  // namespace xplore::ddqn
