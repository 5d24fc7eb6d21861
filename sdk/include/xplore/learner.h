// SPDX-License-Identifier: MIT
// The learner interface: a value-based agent that acts, updates and reports TD errors.
#pragma once

#include <span>
#include <string>

#include "xplore/archive.h"
#include "xplore/batch.h"
#include "xplore/env.h"
#include "xplore/metrics.h"
#include "xplore/rng.h"

namespace xplore {

enum class ActMode {
  greedy,     // the learner's best action (evaluation, and what explorers perturb)
  behaviour,  // the learner's own stochastic behaviour, where it has one
};

// What the kernel gives a learner at construction.
struct LearnerContext {
  EnvSpec spec;
  Rng rng;           // this learner's own stream
  int threads = 1;   // the run's thread budget
  std::string name;  // "learner", or e.g. "qxplore/qx"
};

class Learner {
 public:
  virtual ~Learner() = default;

  // Writes an action for one observation (action space layout; a discrete index as a float).
  virtual void act(std::span<const float> obs, ActMode mode, std::span<float> action) = 0;

  // One gradient step (with its target updates) on a batch.
  virtual void update(const Batch& batch) = 0;

  // Signed TD error per sample, delta = Q(s,a) - (r + gamma (1 - terminated) Q'(s', pi(s'))),
  // from the current networks and their targets. Writes batch.size() values.
  virtual void td_error(const Batch& batch, std::span<float> out) = 0;

  // Scalars averaged since the last report (losses, Q statistics); then resets them.
  virtual void report(Metrics& out) { (void)out; }

  // The whole state: networks, optimiser moments, counters, RNG streams.
  virtual void save(ArchiveWriter& out) const = 0;
  virtual void load(const ArchiveReader& in) = 0;
};

}  // namespace xplore
