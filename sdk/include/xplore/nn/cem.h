// SPDX-License-Identifier: MIT
// The cross-entropy method over normalised actions in [-1, 1] (QT-Opt / CGP style).
#pragma once

#include <functional>
#include <span>
#include <vector>

#include "xplore/pimpl.h"
#include "xplore/rng.h"

namespace xplore::nn {

class Mlp;

struct CemConfig {
  int samples = 64;    // candidates per problem and iteration
  int elites = 6;      // best candidates that refit the Gaussian
  int iterations = 2;
  float init_std = 1.0f;
  float min_std = 1e-3f;  // floor on the refitted std, so a collapsed elite set still explores
};

// Scores `rows` candidate actions (rows x action_dim, in [-1, 1]) into scores[rows];
// rows is groups * samples, candidates of group g are rows g*samples .. (g+1)*samples-1.
using CemScoreFn = std::function<void(const float* candidates, int rows, float* scores)>;

// Solves `groups` independent maximisations at once. Each keeps a per-dimension Gaussian
// over pre-squash values (mean 0, std init_std at the start); samples are squashed with
// tanh into [-1, 1]; the elites refit mean and std; the best candidate seen in any
// iteration is the answer (the first one on ties). Gaussian noise comes from `rng` in
// pairs (Box-Muller, both values kept, one 64-bit draw per pair), so a call is
// deterministic for an Rng state. Buffers are reused across calls: once warm for a group
// count, maximize allocates nothing. A NaN score counts as -infinity.
class Cem {
 public:
  Cem();
  Cem(int action_dim, CemConfig config);
  XPLORE_PIMPL_MEMBERS(Cem);

  // Writes groups x action_dim best actions into `out`.
  void maximize(int groups, Rng& rng, const CemScoreFn& score, float* out);

  // maximize over a critic, the objective of Q-learning's actions: candidate a of group g
  // scores critic([group_x[g], a]), the critic taking group_dim + action_dim inputs (the
  // state part first) to one output; the same bits as maximize with a score function that
  // calls critic.forward_grouped. Each of this Cem's threads samples and scores whole
  // parts of the candidates (the critic's own thread count is not used), so the sampling
  // is shared too and a part goes from its samples to its scores with no hand-over between;
  // the critic's weights are read once per call.
  void maximize_critic(int groups, Rng& rng, Mlp& critic, const float* group_x, float* out);

  // Threads that share the sampling, sorting and refits of a call (1, the default: the
  // caller alone), and with maximize_critic the scoring too; results are the same at any
  // thread count. maximize's scoring function brings its own threads.
  void set_threads(int threads);

  int action_dim() const;
  const CemConfig& config() const;

 private:
  struct Impl;  // the Gaussians and the sampling buffers (src/nn/cem.cc)
  Pimpl<Impl> impl_;
};

}  // namespace xplore::nn
