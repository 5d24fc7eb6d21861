// SPDX-License-Identifier: MIT
// RndError: RND's novelty of s' as r_x, and its predictor step.
#include "rnd_error.h"

namespace xplore::qxplore {

RndError::RndError(const EnvSpec& spec, const bonus::RndConfig& config, Rng init)
    : rnd_(spec.observation.dim(), config, init) {}

void RndError::compute(const Batch& batch, std::span<float> out) {
  rnd_.error(batch.next_obs_data(), batch.size(), out.data());
}

void RndError::train(const Batch& learner_batch, const Batch& rx_batch) {
  (void)learner_batch;
  loss_.add(rnd_.train(rx_batch.next_obs_data(), rx_batch.size()));
}

void RndError::observe(std::span<const float> next_obs) { rnd_.observe(next_obs); }

void RndError::report(Metrics& out) {
  out.add("rnd_loss", loss_.mean());
  loss_.reset();
}

void RndError::save(ArchiveWriter& out) const {
  ArchiveWriter rnd_out = out.scope("rnd");
  rnd_.save(rnd_out);
  loss_.save(out, "rnd_loss");
}

void RndError::load(const ArchiveReader& in) {
  rnd_.load(in.scope("rnd"));
  loss_.load(in, "rnd_loss");
}

}  // namespace xplore::qxplore
