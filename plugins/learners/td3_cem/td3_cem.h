// SPDX-License-Identifier: MIT
// td3_cem-v1: TD3 (twin critics, target smoothing, delayed soft targets) whose policy is
// the cross-entropy method over Q1, or optionally a deterministic tanh actor.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "xplore/config_schema.h"
#include "xplore/learner.h"
#include "xplore/nn/cem.h"
#include "xplore/nn/mlp.h"
#include "xplore/nn/optim.h"
#include "xplore/params.h"

namespace xplore::td3_cem {

// The component id this learner registers under.
inline constexpr const char* kComponentId = "td3_cem-v1";

// Which policy picks actions and the TD target's next action.
enum class PolicyKind { cem, actor };

// Every setting of the learner, read once from validated parameters.
struct Config {
  int hidden = 256;
  int layers = 2;
  float lr = 1e-3f;
  float actor_lr = 1e-3f;
  float gamma = 0.99f;
  float tau = 0.005f;
  int policy_delay = 2;
  float target_noise = 0.2f;
  float target_noise_clip = 0.5f;
  int cem_samples = 64;
  int cem_elites = 6;
  int cem_iterations = 2;
  PolicyKind policy = PolicyKind::cem;
};

// The parameter schema of td3_cem-v1, each parameter bound to its Config field (whose
// initialiser is the default) with its bounds and documentation; reading throws
// ParamError for combinations a range cannot express (more elites than samples).
const ConfigSchema<Config>& config_schema();
inline ParamSchema make_schema() { return config_schema().schema(); }
inline Config config_from_params(const Params& params) { return config_schema().read(params); }

// The factory registered for td3_cem-v1; throws std::invalid_argument for a non-Box
// action space or unusable bounds.
std::unique_ptr<Learner> make_learner(const Params& params, const LearnerContext& ctx);

class Td3Cem final : public Learner {
 public:
  // Builds and initialises every network from the context's RNG stream.
  Td3Cem(const Config& config, const LearnerContext& ctx);
  Td3Cem(const Td3Cem&) = delete;
  Td3Cem& operator=(const Td3Cem&) = delete;

  // Writes the policy's action for one observation, in the env's action units.
  void act(std::span<const float> obs, ActMode mode, std::span<float> action) override;
  // One critic step on both critics; every policy_delay steps an actor step and the soft
  // target updates.
  void update(const Batch& batch) override;
  // Signed Q1(s,a) - y per sample, y from the target networks without smoothing noise.
  void td_error(const Batch& batch, std::span<float> out) override;
  // Adds critic_loss, q_mean (and actor_loss with the actor policy) averaged since the
  // last report, NaN where no update ran; then resets the averages.
  void report(Metrics& out) override;
  // Writes networks, targets, optimiser moments, counters, RNG streams and averages.
  void save(ArchiveWriter& out) const override;
  // Restores everything save() wrote; throws ArchiveError on a mismatch of shape or policy.
  void load(const ArchiveReader& in) override;

  // The next actions the TD target uses for `rows` next observations, in normalised
  // units and before smoothing noise; draws from the same stream as td_error (for tests).
  void target_actions(const float* next_obs, int rows, float* out);

  // Read access to the networks, for tests and diagnostics; critic index 0 or 1.
  const nn::Mlp& critic(int i) const { return critics_[i]; }
  const nn::Mlp& target_critic(int i) const { return target_critics_[i]; }
  const nn::Mlp& actor() const { return actor_; }
  const nn::Mlp& target_actor() const { return target_actor_; }
  const Config& config() const { return config_; }
  std::uint64_t num_updates() const { return updates_; }

  // Env units <-> normalised [-1, 1] units of one action.
  void to_env_units(const float* normalised, float* env) const;
  void to_normalised(const float* env, float* normalised) const;

 private:
  void check_batch(const Batch& batch, const char* what) const;
  void reserve_rows(int rows);
  // Writes [obs, action] rows for the critics from separate obs and action buffers.
  void pack_inputs(const float* obs, const float* action, int rows, float* out) const;
  // Writes the batch's [s, normalised a] rows into critic_in_.
  void pack_batch_inputs(const Batch& batch);
  // Next actions for the TD target from the target policy, with `cem_rng` for CEM.
  void next_actions(const float* next_obs, int rows, Rng& cem_rng, float* out);
  // y = r + gamma (1 - terminated) min(Q1', Q2') at the target policy's next actions.
  void compute_targets(const Batch& batch, bool smooth, Rng& cem_rng);
  // one critic's training step on critic_in_ against y_ (the two may run side by side)
  struct CriticStep {
    float loss;
    double q_mean;
  };
  CriticStep critic_step(int i, int rows);
  float actor_step(const float* obs, int rows);

  Config config_;
  std::string name_;
  int obs_dim_ = 0, act_dim_ = 0;
  std::vector<float> act_low_, act_high_;      // the env's Box bounds
  std::vector<float> act_offset_, act_scale_;  // env = offset + scale * normalised

  nn::Mlp critics_[2], target_critics_[2];
  nn::Mlp actor_, target_actor_;  // empty with the CEM policy
  nn::Adam critic_opts_[2], actor_opt_;
  nn::Cem cem_;

  Rng act_cem_rng_, target_cem_rng_, td_cem_rng_, noise_rng_;
  std::uint64_t updates_ = 0;
  RunningAverage critic_loss_, q_mean_, actor_loss_;  // between reports

  // scratch, sized to the largest batch seen and reused
  std::vector<float> critic_in_;   // rows x (obs + act): [s, a]
  std::vector<float> target_in_;   // rows x (obs + act): [s', a']
  std::vector<float> next_act_;    // rows x act, normalised
  std::vector<float> batch_act_;   // rows x act, the batch's actions normalised
  std::vector<float> y_;           // rows
  std::vector<float> dy_[2];       // rows, one per critic
  int threads_ = 1;                // the run's thread budget
  std::vector<float> dx_;          // rows x (obs + act)
  std::vector<float> da_;          // rows x act
  std::vector<float> act_norm_;    // one action, normalised
};

}  // namespace xplore::td3_cem
