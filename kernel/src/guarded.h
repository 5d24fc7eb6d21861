// SPDX-License-Identifier: MIT
// The kernel's side of every call into a learner or an explorer: an exception becomes a
// ComponentError naming the plugin, its file, the component, the call and the step; a
// non-finite action, TD error or reported loss is stopped as the fault of the component
// that made it; and a learner's batch is checked before the learner sees it, so nothing
// trains on a value that is not finite. The explorer is handed the guarded learner, so
// the calls it makes (QXplore's td_error on Q, Qx's update) are guarded too.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "components.h"
#include "xplore/explorer.h"
#include "xplore/learner.h"

namespace xplore::kernel {

// The iteration the trainer is at, shared by every guard of a run (for the messages).
struct RunClock {
  std::int64_t step = 0;
};

class GuardedLearner final : public Learner {
 public:
  // `who` names the learner ("plugin 'td3_cem' (...), learner 'td3_cem-v1'", with the
  // instance when it is not the primary one).
  GuardedLearner(std::shared_ptr<Learner> inner, std::string who, const RunClock& clock);
  // Who fills this learner's batches (the explorer), named when a batch is not finite.
  void set_batch_maker(std::string who) { batch_maker_ = std::move(who); }

  void act(std::span<const float> obs, ActMode mode, std::span<float> action) override;
  void update(const Batch& batch) override;
  void td_error(const Batch& batch, std::span<float> out) override;
  void report(Metrics& out) override;
  void save(ArchiveWriter& out) const override;
  void load(const ArchiveReader& in) override;

 private:
  std::shared_ptr<Learner> inner_;
  std::string who_, batch_maker_;
  const RunClock& clock_;
  std::int64_t updates_since_report_ = 0;
};

class GuardedExplorer final : public Explorer {
 public:
  GuardedExplorer(std::shared_ptr<Explorer> inner, std::string who, const RunClock& clock);

  int num_actors() const override;
  std::string actor_name(int actor) const override;
  void act(int actor, std::span<const float> obs, std::span<float> action) override;
  void observe(int actor, const TransitionView& t) override;
  void make_batch(std::span<ReplayBuffer* const> streams, Batch& batch) override;
  void update(std::span<ReplayBuffer* const> streams) override;
  std::vector<std::string> eval_policies() const override;
  void eval_act(int policy, std::span<const float> obs, std::span<float> action) override;
  void report(Metrics& out) override;
  void save(ArchiveWriter& out) const override;
  void load(const ArchiveReader& in) override;

 private:
  std::shared_ptr<Explorer> inner_;
  std::string who_;
  const RunClock& clock_;
};

// The first non-finite value of a batch, as "reward[3] inf" (empty when all are finite).
std::string non_finite_in(const Batch& batch);

}  // namespace xplore::kernel
