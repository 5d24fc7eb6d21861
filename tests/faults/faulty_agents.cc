// SPDX-License-Identifier: MIT
// A test plugin with a learner and an explorer that each inject one fault on purpose, at
// a chosen step, so the kernel's attribution can be checked: an exception from any call,
// a non-finite action, TD error, batch reward or loss, a factory that hangs, two actors
// given one name; and two that only the conformance suites can see (an update that
// learns nothing, a make_batch that writes nothing), so those suites are shown to fail
// them. Without a
// fault both are small but real: a linear Q-function with a linear tanh policy trained by
// TD, and a one-actor explorer that adds Gaussian noise to the learner's greedy action
// and asks the learner for TD errors, as QXplore does.
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "xplore/plugin.h"

namespace {

using namespace xplore;

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

void hang_if(const Params& p) {
  if (p.get_string("fault") == "hang_factory")
    std::this_thread::sleep_for(std::chrono::duration<double>(p.get_real("hang_s")));
}

void add_fault_params(ParamSchema& s, std::initializer_list<const char*> faults) {
  std::vector<std::string> names = {"none", "hang_factory"};
  for (const char* f : faults) names.emplace_back(f);
  s.add_string("fault", "none", "the fault to inject").one_of(names);
  s.add_int("at_step", 250, "the trainer iteration from which the fault happens").at_least(1);
  s.add_int("warmup_steps", 50, "the run's trainer.warmup_steps (the learner counts its updates from it)").at_least(0);
  s.add_real("hang_s", 30, "how long the factory hangs (fault = hang_factory)").range(0, 3600);
}

// ---- the learner: Q(s, a) = q . [s, a, 1], policy a = tanh(W s) ----------------------

class FaultyLearner : public Learner {
 public:
  FaultyLearner(const Params& p, const LearnerContext& ctx)
      : fault_(ctx.name == "learner" ? p.get_string("fault") : "none"),  // the primary learner only
        at_update_(p.get_int("at_step") - p.get_int("warmup_steps")),
        obs_dim_(ctx.spec.observation.dim()),
        act_dim_(ctx.spec.action.dim()),
        q_(obs_dim_ + act_dim_ + 1, 0.0f),
        w_(act_dim_ * obs_dim_, 0.0f) {
    // a tanh policy gives continuous actions
    if (!ctx.spec.action.is_box()) throw std::invalid_argument("fault/FaultyLearner-v0 needs a box action space");
    Rng rng = ctx.rng;
    for (float& x : w_) x = rng.uniform(-0.1f, 0.1f);
    for (float& x : q_) x = rng.uniform(-0.1f, 0.1f);
  }
  void act(std::span<const float> obs, ActMode, std::span<float> action) override {
    if (faulty("act_throw")) throw std::runtime_error("injected fault: act_throw");
    policy(obs, action);
    if (faulty("act_nan")) action[0] = kNaN;
  }
  void update(const Batch& b) override {
    ++updates_;
    if (faulty("update_throw")) throw std::runtime_error("injected fault: update_throw");
    if (faulty("update_noop")) return;  // learns nothing: the conformance suite must fail it
    std::vector<float> delta(b.size());
    td(b, delta);
    double loss = 0;
    for (std::size_t i = 0; i < b.size(); ++i) {
      loss += delta[i] * delta[i];
      // gradient step on 0.5 delta^2 through Q(s, a); the policy climbs dQ/da
      const auto s = b.obs(i), a = b.action(i);
      for (std::size_t k = 0; k < obs_dim_; ++k) q_[k] -= kLr * delta[i] * s[k];
      for (std::size_t k = 0; k < act_dim_; ++k) q_[obs_dim_ + k] -= kLr * delta[i] * a[k];
      q_.back() -= kLr * delta[i];
      for (std::size_t j = 0; j < act_dim_; ++j)
        for (std::size_t k = 0; k < obs_dim_; ++k) w_[j * obs_dim_ + k] += kLr * 0.1f * q_[obs_dim_ + j] * s[k];
    }
    loss_sum_ += faulty("loss_nan") ? std::nan("") : loss / static_cast<double>(b.size());
    ++loss_count_;
  }
  void td_error(const Batch& b, std::span<float> out) override {
    if (faulty("td_error_throw")) throw std::runtime_error("injected fault: td_error_throw");
    td(b, out);
    if (faulty("td_error_nan")) out[b.size() / 2] = kNaN;
  }
  void report(Metrics& m) override {
    m.add("loss", loss_count_ ? loss_sum_ / static_cast<double>(loss_count_) : 0.0);
    loss_sum_ = 0;
    loss_count_ = 0;
  }
  void save(ArchiveWriter& out) const override {
    if (faulty("save_throw")) throw std::runtime_error("injected fault: save_throw");
    out.put_floats("q", q_);
    out.put_floats("w", w_);
    out.put_u64("updates", static_cast<std::uint64_t>(updates_));
    out.put_f64("loss_sum", loss_sum_);
    out.put_u64("loss_count", static_cast<std::uint64_t>(loss_count_));
  }
  void load(const ArchiveReader& in) override {
    in.get_floats("q", q_);
    in.get_floats("w", w_);
    updates_ = static_cast<std::int64_t>(in.get_u64("updates"));
    loss_sum_ = in.get_f64("loss_sum");
    loss_count_ = static_cast<std::int64_t>(in.get_u64("loss_count"));
  }

 private:
  static constexpr float kLr = 1e-3f, kGamma = 0.9f;
  bool faulty(const char* f) const { return fault_ == f && updates_ >= at_update_; }
  void policy(std::span<const float> s, std::span<float> a) const {
    for (std::size_t j = 0; j < act_dim_; ++j) {
      float z = 0;
      for (std::size_t k = 0; k < obs_dim_; ++k) z += w_[j * obs_dim_ + k] * s[k];
      a[j] = std::tanh(z);
    }
  }
  float q(std::span<const float> s, std::span<const float> a) const {
    float v = q_.back();
    for (std::size_t k = 0; k < obs_dim_; ++k) v += q_[k] * s[k];
    for (std::size_t k = 0; k < act_dim_; ++k) v += q_[obs_dim_ + k] * a[k];
    return v;
  }
  void td(const Batch& b, std::span<float> out) const {
    std::vector<float> next(act_dim_);
    for (std::size_t i = 0; i < b.size(); ++i) {
      policy(b.next_obs(i), next);
      // td_error_bootstraps_terminal: the next state's value counted at a terminal transition too
      const float live = faulty("td_error_bootstraps_terminal") ? 1.0f : 1 - b.terminated()[i];
      const float target = b.reward()[i] + kGamma * live * q(b.next_obs(i), next);
      out[i] = q(b.obs(i), b.action(i)) - target;
    }
  }

  std::string fault_;
  std::int64_t at_update_;
  std::size_t obs_dim_, act_dim_;
  std::vector<float> q_, w_;
  std::int64_t updates_ = 0, loss_count_ = 0;
  double loss_sum_ = 0;
};

// ---- the explorer: greedy + N(0, 0.1), uniform batches, TD errors of the learner -----

class FaultyExplorer : public Explorer {
 public:
  FaultyExplorer(const Params& p, const ExplorerContext& ctx)
      : fault_(p.get_string("fault")), at_step_(p.get_int("at_step")), learner_(ctx.learner), rng_(ctx.rng),
        td_(ctx.batch_size), batch_(ctx.batch_size, ctx.spec.observation.dim(), ctx.spec.action.dim()) {
    // Gaussian noise is for continuous actions
    if (!ctx.spec.action.is_box()) throw std::invalid_argument("fault/FaultyExplorer-v0 needs a box action space");
  }
  // actors_named_alike: two actors (both act alike on stream 0's data), both called "twin"
  int num_actors() const override { return fault_ == "actors_named_alike" ? 2 : 1; }
  std::string actor_name(int actor) const override {
    return fault_ == "actors_named_alike" ? "twin" : Explorer::actor_name(actor);
  }
  void act(int, std::span<const float> obs, std::span<float> action) override {
    const std::int64_t step = observed_ + 1;  // act comes before this iteration's observe
    if (faulty("act_throw", step)) throw std::runtime_error("injected fault: act_throw");
    learner_->act(obs, ActMode::greedy, action);
    for (float& a : action) a = std::clamp(a + 0.1f * rng_.normal(), -1.0f, 1.0f);
    if (faulty("act_nan", step)) action[0] = kNaN;
  }
  void observe(int, const TransitionView&) override {
    ++observed_;
    if (faulty("observe_throw", observed_)) throw std::runtime_error("injected fault: observe_throw");
  }
  void make_batch(std::span<ReplayBuffer* const> streams, Batch& batch) override {
    if (faulty("make_batch_throw", observed_)) throw std::runtime_error("injected fault: make_batch_throw");
    if (faulty("make_batch_blank", observed_)) return;  // writes nothing: the conformance suite must fail it
    sample_uniform(*streams[0], rng_, batch);
    if (faulty("batch_inf_reward", observed_)) batch.reward()[3] = std::numeric_limits<float>::infinity();
  }
  void update(std::span<ReplayBuffer* const> streams) override {
    if (faulty("update_throw", observed_)) throw std::runtime_error("injected fault: update_throw");
    sample_uniform(*streams[0], rng_, batch_);
    learner_->td_error(batch_, td_);
    for (float d : td_) td_abs_ += std::abs(d) / static_cast<double>(td_.size());
    ++updates_;
  }
  void report(Metrics& m) override {
    m.add("td_abs", updates_ ? td_abs_ / static_cast<double>(updates_) : 0.0);
    td_abs_ = 0;
    updates_ = 0;
  }
  void save(ArchiveWriter& out) const override {
    if (faulty("save_throw", observed_)) throw std::runtime_error("injected fault: save_throw");
    out.put_rng("rng", rng_);
    out.put_u64("observed", static_cast<std::uint64_t>(observed_));
    out.put_f64("td_abs", td_abs_);
    out.put_u64("updates", static_cast<std::uint64_t>(updates_));
  }
  void load(const ArchiveReader& in) override {
    in.get_rng("rng", rng_);
    observed_ = static_cast<std::int64_t>(in.get_u64("observed"));
    td_abs_ = in.get_f64("td_abs");
    updates_ = static_cast<std::int64_t>(in.get_u64("updates"));
  }

 private:
  bool faulty(const char* f, std::int64_t step) const { return fault_ == f && step >= at_step_; }

  std::string fault_;
  std::int64_t at_step_;
  Learner* learner_;
  Rng rng_;
  std::vector<float> td_;
  Batch batch_;
  std::int64_t observed_ = 0, updates_ = 0;
  double td_abs_ = 0;
};

}  // namespace

XPLORE_PLUGIN("faulty_agents", "1.0.0", registry) {
  ParamSchema learner;
  add_fault_params(learner, {"act_throw", "act_nan", "update_throw", "td_error_throw", "td_error_nan", "loss_nan",
                             "save_throw", "update_noop", "td_error_bootstraps_terminal"});
  registry.add_learner("fault/FaultyLearner-v0", "a linear TD learner with one injected fault", learner,
                       [](const Params& p, const LearnerContext& ctx) -> std::unique_ptr<Learner> {
                         hang_if(p);
                         return std::make_unique<FaultyLearner>(p, ctx);
                       });
  ParamSchema explorer;
  add_fault_params(explorer, {"act_throw", "act_nan", "observe_throw", "make_batch_throw", "batch_inf_reward",
                              "update_throw", "save_throw", "make_batch_blank", "actors_named_alike"});
  registry.add_explorer("fault/FaultyExplorer-v0", "greedy + Gaussian noise with one injected fault", explorer,
                        [](const Params& p, const ExplorerContext& ctx) -> std::unique_ptr<Explorer> {
                          hang_if(p);
                          return std::make_unique<FaultyExplorer>(p, ctx);
                        });
}
