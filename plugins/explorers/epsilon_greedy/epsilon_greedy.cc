// SPDX-License-Identifier: MIT
// epsilon_greedy-v1: the shared ActionNoise over the learner's greedy action, one actor,
// uniform replay.
#include "epsilon_greedy.h"

#include <stdexcept>

namespace xplore::epsilon_greedy {

EpsilonGreedy::EpsilonGreedy(Config config, const ExplorerContext& context)
    : noise_(config, context.spec.action, context.learner, context.rng.derive("act")),
      sample_rng_(context.rng.derive("sample")) {
  if (!context.learner) throw std::invalid_argument("epsilon_greedy-v1: the context has no learner");
}

void EpsilonGreedy::act(int actor, std::span<const float> obs, std::span<float> action) {
  if (actor != 0) throw std::out_of_range("epsilon_greedy-v1 has one actor; asked for actor " + std::to_string(actor));
  noise_.act(obs, action);
}

void EpsilonGreedy::make_batch(std::span<ReplayBuffer* const> streams, Batch& batch) {
  sample_uniform(*streams[0], sample_rng_, batch);
}

void EpsilonGreedy::save(ArchiveWriter& out) const {
  noise_.save(out, "noise");
  out.put_rng("sample_rng", sample_rng_);
}

void EpsilonGreedy::load(const ArchiveReader& in) {
  noise_.load(in, "noise");
  in.get_rng("sample_rng", sample_rng_);
}

}  // namespace xplore::epsilon_greedy
