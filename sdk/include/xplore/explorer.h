// SPDX-License-Identifier: MIT
// The explorer interface: how behaviour data is gathered and what the learner trains on.
#pragma once

#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "xplore/archive.h"
#include "xplore/batch.h"
#include "xplore/env.h"
#include "xplore/learner.h"
#include "xplore/metrics.h"
#include "xplore/params.h"
#include "xplore/replay.h"
#include "xplore/rng.h"

namespace xplore {

// One transition, as an actor just saw it.
struct TransitionView {
  std::span<const float> obs;
  std::span<const float> action;
  float reward = 0;
  std::span<const float> next_obs;
  bool terminated = false;
  bool truncated = false;
};

// What the kernel gives an explorer at construction.
struct ExplorerContext {
  EnvSpec spec;
  Learner* learner = nullptr;  // the primary learner (owned by the kernel)
  // Makes another learner of the primary's kind; `overrides` replace manifest values of
  // the primary learner's table, `name` names its RNG stream and its metrics.
  std::function<std::shared_ptr<Learner>(const Params& overrides, const std::string& name)> make_learner;
  Rng rng;          // this explorer's own stream
  int threads = 1;
  std::size_t batch_size = 0;  // rows of every learner batch
};

class Explorer {
 public:
  virtual ~Explorer() = default;

  // How many behaviour actors this explorer drives; the kernel gives each one its own
  // env instance and replay stream, in this order.
  virtual int num_actors() const = 0;

  // The name of actor `actor` in metric columns ("env/q_actor/x_max"); "actor<k>" unless
  // the explorer names its actors. Used only when there are several.
  virtual std::string actor_name(int actor) const { return "actor" + std::to_string(actor); }

  // The behaviour action of actor `actor` for an observation.
  virtual void act(int actor, std::span<const float> obs, std::span<float> action) = 0;

  // Told of every transition after the kernel stored it in that actor's stream.
  virtual void observe(int actor, const TransitionView& t) { (void)actor; (void)t; }

  // Fills the primary learner's batch (batch.size() rows) from the actors' streams and
  // shapes its rewards. Every stream holds at least one transition when this is called.
  virtual void make_batch(std::span<ReplayBuffer* const> streams, Batch& batch) = 0;

  // The explorer's own training, after the learner's update (RND's predictor, Qx).
  virtual void update(std::span<ReplayBuffer* const> streams) { (void)streams; }

  // Policies of the explorer's own that evaluation should report beside the learner's
  // (QXplore's Qx policy). Names become metric prefixes.
  virtual std::vector<std::string> eval_policies() const { return {}; }
  virtual void eval_act(int policy, std::span<const float> obs, std::span<float> action) {
    (void)policy; (void)obs; (void)action;
  }

  virtual void report(Metrics& out) { (void)out; }
  virtual void save(ArchiveWriter& out) const = 0;
  virtual void load(const ArchiveReader& in) = 0;
};

// "" when the explorer's actors have names fit for metric columns (with several actors:
// each non-empty, without ',', '/', quotes or spaces, and no two alike); else what is
// wrong, naming the actor.
std::string check_actor_names(const Explorer& explorer);

// Helper for explorers with one actor: a batch drawn uniformly from stream 0.
void sample_uniform(const ReplayBuffer& stream, Rng& rng, Batch& batch);

}  // namespace xplore
