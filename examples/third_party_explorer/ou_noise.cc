// SPDX-License-Identifier: MIT
// An example third-party explorer: the learner's greedy action plus Ornstein-Uhlenbeck
// noise (temporally correlated, as DDPG used), one actor, uniform replay.
#include <algorithm>
#include <cmath>
#include <vector>

#include "xplore/plugin.h"

namespace {

class OuNoise : public xplore::Explorer {
 public:
  OuNoise(const xplore::Params& p, const xplore::ExplorerContext& ctx)
      : spec_(ctx.spec), learner_(ctx.learner), rng_(ctx.rng),
        theta_(static_cast<float>(p.get_real("theta"))), sigma_(static_cast<float>(p.get_real("sigma"))) {
    if (!spec_.action.is_box()) throw xplore::ParamError("sigma", "ou_noise-v1 needs a Box action space");
    state_.assign(spec_.action.dim(), 0.0f);
    greedy_.resize(spec_.action.dim());
  }

  int num_actors() const override { return 1; }

  void act(int, std::span<const float> obs, std::span<float> action) override {
    learner_->act(obs, xplore::ActMode::greedy, greedy_);
    for (std::size_t i = 0; i < action.size(); ++i) {
      // dx = -theta x + sigma N(0, 1), in units of half the action range
      state_[i] += -theta_ * state_[i] + sigma_ * rng_.normal();
      const float lo = spec_.action.low()[i], hi = spec_.action.high()[i];
      action[i] = std::clamp(greedy_[i] + state_[i] * 0.5f * (hi - lo), lo, hi);
    }
  }

  void observe(int, const xplore::TransitionView& t) override {
    if (t.terminated || t.truncated) std::fill(state_.begin(), state_.end(), 0.0f);  // a new episode
  }

  void make_batch(std::span<xplore::ReplayBuffer* const> streams, xplore::Batch& batch) override {
    xplore::sample_uniform(*streams[0], rng_, batch);
  }

  void report(xplore::Metrics& out) override {
    double norm = 0;
    for (float x : state_) norm += x * x;
    out.add("noise_norm", std::sqrt(norm));
  }

  void save(xplore::ArchiveWriter& out) const override {
    out.put_rng("rng", rng_);
    out.put_floats("state", state_);
  }
  void load(const xplore::ArchiveReader& in) override {
    in.get_rng("rng", rng_);
    in.get_floats("state", state_);
  }

 private:
  xplore::EnvSpec spec_;
  xplore::Learner* learner_;
  xplore::Rng rng_;
  float theta_, sigma_;
  std::vector<float> state_, greedy_;
};

xplore::ParamSchema schema() {
  xplore::ParamSchema s;
  s.add_real("theta", 0.15, "mean reversion rate of the noise process").range(0, 1);
  s.add_real("sigma", 0.2, "noise scale, as a fraction of half the action range").range(0, 10);
  return s;
}

}  // namespace

XPLORE_PLUGIN("ou_noise", "0.1.0", registry) {
  registry.add_explorer("example/ou_noise-v1", "Greedy action plus Ornstein-Uhlenbeck noise (DDPG style)", schema(),
                        [](const xplore::Params& p, const xplore::ExplorerContext& ctx) {
                          return std::make_unique<OuNoise>(p, ctx);
                        });
}
