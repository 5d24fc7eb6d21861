// SPDX-License-Identifier: MIT
// An example third-party learner: DQN (Mnih et al., 2015) on the SDK's networks. Q is an
// xplore::nn::Mlp trained with xplore::nn::Adam on the Huber loss of its TD error against
// a target network copied every `target_update` updates; Discrete actions only.
#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <vector>

#include "xplore/nn/mlp.h"
#include "xplore/nn/optim.h"
#include "xplore/plugin.h"

namespace {

namespace nn = xplore::nn;

class MlpDqn : public xplore::Learner {
 public:
  MlpDqn(const xplore::Params& p, const xplore::LearnerContext& ctx)
      : gamma_(static_cast<float>(p.get_real("gamma"))),
        target_update_(static_cast<std::uint64_t>(p.get_int("target_update"))) {
    if (!ctx.spec.action.is_discrete())
      throw std::invalid_argument("example/mlp_dqn-v1 takes Discrete actions only, not " + ctx.spec.action.describe());
    const int obs = static_cast<int>(ctx.spec.observation.dim());
    actions_ = static_cast<int>(ctx.spec.action.n());
    const int hidden = static_cast<int>(p.get_int("hidden"));
    q_ = nn::Mlp({obs, hidden, hidden, actions_}, nn::Activation::relu);
    xplore::Rng init = ctx.rng.derive("init");
    q_.init(init);
    target_ = nn::Mlp({obs, hidden, hidden, actions_}, nn::Activation::relu);
    target_.copy_from(q_);
    adam_ = nn::Adam(q_.num_params(), {static_cast<float>(p.get_real("lr"))});
  }

  void act(std::span<const float> obs, xplore::ActMode, std::span<float> action) override {
    const auto q = q_.forward(obs.data(), 1);
    action[0] = static_cast<float>(std::max_element(q.begin(), q.end()) - q.begin());
  }

  void update(const xplore::Batch& batch) override {
    const int rows = static_cast<int>(batch.size());
    deltas(batch, delta_);  // Q(s, a) - y, from the online and target networks
    // dL/dQ for the Huber loss (quadratic within 1), only at the taken actions
    grad_.assign(static_cast<std::size_t>(rows * actions_), 0.0f);
    double loss = 0;
    for (int i = 0; i < rows; ++i) {
      const float d = delta_[static_cast<std::size_t>(i)];
      loss += std::abs(d) <= 1.0f ? 0.5 * d * d : std::abs(d) - 0.5;
      grad_[static_cast<std::size_t>(i * actions_ + taken(batch, i))] = std::clamp(d, -1.0f, 1.0f) / static_cast<float>(rows);
    }
    q_.zero_grad();  // backward goes through deltas()'s last forward, Q's on the batch
    q_.backward(grad_.data());
    adam_.step(q_.params(), q_.grads());
    if (++updates_ % target_update_ == 0) target_.copy_from(q_);
    loss_.add(loss / rows);
  }

  void td_error(const xplore::Batch& batch, std::span<float> out) override {
    deltas(batch, delta_);
    std::copy(delta_.begin(), delta_.begin() + static_cast<std::ptrdiff_t>(batch.size()), out.begin());
  }

  void report(xplore::Metrics& out) override {
    out.add("loss", loss_.mean_or_nan());
    loss_.reset();
  }

  void save(xplore::ArchiveWriter& out) const override {
    q_.save(out, "q");
    target_.save(out, "target");
    adam_.save(out, "adam");
    out.put_u64("updates", updates_);
    loss_.save(out, "loss");
  }
  void load(const xplore::ArchiveReader& in) override {
    q_.load(in, "q");
    target_.load(in, "target");
    adam_.load(in, "adam");
    updates_ = in.get_u64("updates");
    loss_.load(in, "loss");
  }

 private:
  int taken(const xplore::Batch& batch, int i) const {
    return std::clamp(static_cast<int>(batch.action(static_cast<std::size_t>(i))[0]), 0, actions_ - 1);
  }

  // delta = Q(s, a) - (r + gamma (1 - terminated) max_a' Q_target(s', a'))
  void deltas(const xplore::Batch& batch, std::vector<float>& out) {
    const int rows = static_cast<int>(batch.size());
    out.resize(static_cast<std::size_t>(rows));
    const auto next = target_.forward(batch.next_obs_data(), rows);
    for (int i = 0; i < rows; ++i) {
      const float* row = next.data() + i * actions_;
      const float best = *std::max_element(row, row + actions_);
      const auto r = static_cast<std::size_t>(i);
      out[r] = batch.reward()[r] + gamma_ * (1.0f - batch.terminated()[r]) * best;
    }
    const auto q = q_.forward(batch.obs_data(), rows);
    for (int i = 0; i < rows; ++i) out[static_cast<std::size_t>(i)] = q[static_cast<std::size_t>(i * actions_ + taken(batch, i))] - out[static_cast<std::size_t>(i)];
  }

  float gamma_;
  std::uint64_t target_update_;
  int actions_ = 0;
  nn::Mlp q_, target_;
  nn::Adam adam_;
  std::uint64_t updates_ = 0;
  std::vector<float> delta_, grad_;
  xplore::RunningAverage loss_;
};

xplore::ParamSchema schema() {
  xplore::ParamSchema s;
  s.add_int("hidden", 64, "units in each of the two hidden ReLU layers").range(1, 4096);
  s.add_real("lr", 1e-3, "Adam's learning rate").range(1e-7, 1.0);
  s.add_real("gamma", 0.99, "discount").range(0.0, 1.0);
  s.add_int("target_update", 100, "updates between copies of Q into its target").at_least(1);
  return s;
}

}  // namespace

XPLORE_PLUGIN("mlp_dqn", "0.1.0", registry) {
  registry.add_learner("example/mlp_dqn-v1", "DQN on the SDK's Mlp and Adam (Discrete actions)", schema(),
                       [](const xplore::Params& p, const xplore::LearnerContext& ctx) {
                         return std::make_unique<MlpDqn>(p, ctx);
                       });
}
