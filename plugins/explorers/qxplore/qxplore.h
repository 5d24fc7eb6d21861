// SPDX-License-Identifier: MIT
// qxplore-v1: two actors, Q and Qx; Qx maximises the primary learner's TD error.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "xplore/action_noise.h"
#include "config.h"
#include "episode_stats.h"
#include "intrinsic.h"
#include "xplore/metrics.h"
#include "xplore/explorer.h"

namespace xplore::qxplore {

// The paper's Algorithm 1 over the SDK's interfaces. Actor 0 acts with the primary
// learner Q, actor 1 with Qx, a second learner of the same kind made through the context.
// Q's batch mixes the streams by R_Q, Qx's by R_Qx; Qx's rewards are replaced by r_x,
// computed with Q's current networks before Q's update. With single_policy there is one
// actor and no Qx, and Q's own batch gets r + rx_scale * r_x from a V(s).
class QXplore final : public Explorer {
 public:
  // Builds Qx (two policies) and the r_x source; throws for an unusable context.
  QXplore(Config config, const ExplorerContext& context);

  int num_actors() const override { return config_.single_policy ? 1 : 2; }
  // "q_actor" (actor 0, Q's policy) and "qx_actor" (actor 1, Qx's)
  std::string actor_name(int actor) const override;
  // Actor 0: Q's greedy action plus noise; actor 1: Qx's greedy action plus noise.
  void act(int actor, std::span<const float> obs, std::span<float> action) override;
  // Counts the actors' training episodes and goals.
  void observe(int actor, const TransitionView& t) override;
  // Fills Q's batch and Qx's batch, computes r_x and trains the ablations' networks.
  void make_batch(std::span<ReplayBuffer* const> streams, Batch& batch) override;
  // One update of Qx on the batch make_batch prepared.
  void update(std::span<ReplayBuffer* const> streams) override;
  // {"qx"} with two policies, none with a single policy.
  std::vector<std::string> eval_policies() const override;
  // Qx's greedy action, without noise.
  void eval_act(int policy, std::span<const float> obs, std::span<float> action) override;
  // r_x statistics, per-actor episode counts, the ablation's losses and Qx's metrics.
  void report(Metrics& out) override;
  // Everything: noise streams, counters, the sampler, r_x sums, the ablation's networks
  // and Qx (through its own save, under "qx/").
  void save(ArchiveWriter& out) const override;
  // Restores what save() wrote; throws ArchiveError for a checkpoint of another layout.
  void load(const ArchiveReader& in) override;

  // Qx (null with a single policy), for tests and diagnostics.
  Learner* qx() const { return qx_.get(); }
  // The batch Qx trains on next, with r_x in its reward column.
  const Batch& qx_batch() const { return qx_batch_; }
  // The r_x values of the last make_batch, before rx_scale.
  std::span<const float> last_rx() const { return rx_; }
  const ActionNoise& noise(int actor) const { return noise_.at(static_cast<std::size_t>(actor)); }
  const EpisodeStats& episodes(int actor) const { return episodes_.at(static_cast<std::size_t>(actor)); }
  const Config& config() const { return config_; }
  std::uint64_t qx_updates() const { return qx_updates_; }

 private:
  void check_actor(int actor, const char* what) const;
  // A string naming the structure a checkpoint must match.
  std::string layout() const;
  void make_two_policy_batches(std::span<ReplayBuffer* const> streams, Batch& batch);
  void make_single_policy_batch(std::span<ReplayBuffer* const> streams, Batch& batch);

  Config config_;
  EnvSpec spec_;
  Learner* learner_ = nullptr;
  std::shared_ptr<Learner> qx_;
  std::unique_ptr<IntrinsicReward> intrinsic_;
  std::array<ActionNoise, 2> noise_;
  std::array<EpisodeStats, 2> episodes_;
  Rng sample_rng_;
  Batch qx_batch_;
  bool qx_batch_ready_ = false;
  std::vector<float> rx_;
  RunningAverage rx_stats_;
  std::uint64_t qx_updates_ = 0;
};

}  // namespace xplore::qxplore
