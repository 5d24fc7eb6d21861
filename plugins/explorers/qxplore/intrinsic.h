// SPDX-License-Identifier: MIT
// Sources of the exploration reward r_x: the interface and the factory.
#pragma once

#include <memory>
#include <span>

#include "config.h"
#include "xplore/archive.h"
#include "xplore/batch.h"
#include "xplore/explorer.h"
#include "xplore/metrics.h"

namespace xplore::qxplore {

// Computes r_x for batch rows from its current state, and trains whatever it owns.
class IntrinsicReward {
 public:
  virtual ~IntrinsicReward() = default;
  // Writes r_x (before rx_scale) for every row of `batch`, from the current networks.
  virtual void compute(const Batch& batch, std::span<float> out) = 0;
  // One training step of the source's own networks. `learner_batch` is the primary
  // learner's batch, `rx_batch` the batch r_x was just computed on (Qx's batch; the same
  // batch with a single policy); each source says which one it learns from.
  virtual void train(const Batch& learner_batch, const Batch& rx_batch) {
    (void)learner_batch;
    (void)rx_batch;
  }
  // Told of every transition an actor made (RND's observation normaliser).
  virtual void observe(std::span<const float> next_obs) { (void)next_obs; }
  // Adds the source's own metrics, averaged since the last report, then resets them.
  virtual void report(Metrics& out) { (void)out; }
  // Writes the source's whole state (networks, optimiser moments, averages).
  virtual void save(ArchiveWriter& out) const { (void)out; }
  // Restores what save() wrote.
  virtual void load(const ArchiveReader& in) { (void)in; }
};

// The source a Config asks for: the learner's TD error (two policies), V(s)'s TD error
// (single policy), the 1-step reward predictor or RND. `init` seeds any network it builds.
std::unique_ptr<IntrinsicReward> make_intrinsic(const Config& config, const ExplorerContext& context, Rng init);

}  // namespace xplore::qxplore
