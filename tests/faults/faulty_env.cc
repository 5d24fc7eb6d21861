// SPDX-License-Identifier: MIT
// A test plugin that injects one fault into an otherwise simple env (a point pushed along
// a line, truncated after 50 steps), in the actor0 instance only, at a chosen step: step
// throws, a NaN observation, an infinite reward, an observation that changes size, a NaN
// episode measure (its one measure, x_max, the furthest right the point has been), or a
// factory that hangs. Two more faults are in every instance, for the env conformance suite
// to catch: jittery_terminates_never_truncates ends an episode whenever the action jumps
// (so random actions end every episode early) and never truncates (so a constant action
// runs past the limit); measure_not_saved leaves x_max out of the saved state.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <thread>

#include "xplore/plugin.h"

namespace {

enum class Fault {
  none,
  throw_in_step,
  nan_observation,
  inf_reward,
  grow_observation,
  nan_measure,
  jittery_terminates_never_truncates,
  measure_not_saved
};

class Faulty : public xplore::Env {
 public:
  Faulty(Fault fault, std::int64_t at_step) : fault_(fault), at_step_(at_step) {
    spec_.observation = xplore::Space::box(2, -100, 100);
    spec_.action = xplore::Space::box(1, -1, 1);
    spec_.max_episode_steps = 50;
    spec_.episode_measures = {"x_max"};
    grown_ = spec_;
    grown_.observation = xplore::Space::box(3, -100, 100);
  }
  const xplore::EnvSpec& spec() const override { return steps_ > at_step_ && fault_ == Fault::grow_observation ? grown_ : spec_; }
  void reset(std::optional<std::uint64_t> seed, std::span<float> obs) override {
    if (seed) x_ = static_cast<double>(*seed % 1000) / 1000.0 - 0.5;
    v_ = 0;
    episode_steps_ = 0;
    last_action_ = 0;
    x_max_ = x_;
    in_episode_ = true;
    write(obs);
  }
  xplore::StepResult step(std::span<const float> action, std::span<float> obs) override {
    if (!in_episode_) throw xplore::EnvUsageError("fault/Faulty-v0: step outside an episode; call reset first");
    if (action.size() != 1) throw xplore::EnvUsageError("fault/Faulty-v0: expected 1 action value");
    ++steps_;
    ++episode_steps_;
    v_ = 0.9 * v_ + 0.1 * action[0];
    x_ = std::clamp(x_ + v_, -10.0, 10.0);
    x_max_ = std::max(x_max_, x_);
    write(obs);
    xplore::StepResult r;
    r.reward = static_cast<float>(-x_ * x_);
    if (fault_ == Fault::jittery_terminates_never_truncates) {
      r.terminated = std::abs(action[0] - last_action_) > 0.5f && episode_steps_ > 1;
    } else {
      r.truncated = episode_steps_ >= spec_.max_episode_steps;
    }
    last_action_ = action[0];
    in_episode_ = !r.terminated && !r.truncated;
    if (steps_ == at_step_) {
      if (fault_ == Fault::throw_in_step) throw std::runtime_error("injected fault: the simulator diverged");
      if (fault_ == Fault::nan_observation) obs[1] = std::numeric_limits<float>::quiet_NaN();
      if (fault_ == Fault::inf_reward) r.reward = std::numeric_limits<float>::infinity();
    }
    return r;
  }
  bool save_state(xplore::ArchiveWriter& out) const override {
    out.put_f64("x", x_);
    out.put_f64("v", v_);
    out.put_u64("steps", static_cast<std::uint64_t>(steps_));
    out.put_u64("episode_steps", static_cast<std::uint64_t>(episode_steps_));
    out.put_f64("last_action", last_action_);
    out.put_u64("in_episode", in_episode_ ? 1 : 0);
    if (fault_ != Fault::measure_not_saved) out.put_f64("x_max", x_max_);
    return true;
  }
  void load_state(const xplore::ArchiveReader& in) override {
    x_ = in.get_f64("x");
    v_ = in.get_f64("v");
    steps_ = static_cast<std::int64_t>(in.get_u64("steps"));
    episode_steps_ = static_cast<std::int64_t>(in.get_u64("episode_steps"));
    last_action_ = static_cast<float>(in.get_f64("last_action"));
    in_episode_ = in.get_u64("in_episode") != 0;
    x_max_ = in.has("x_max") ? in.get_f64("x_max") : 0.0;
  }
  void measure_episode(std::span<double> out) const override {
    out[0] = fault_ == Fault::nan_measure && steps_ >= at_step_ ? std::numeric_limits<double>::quiet_NaN() : x_max_;
  }

 private:
  void write(std::span<float> obs) const {
    obs[0] = static_cast<float>(x_);
    obs[1] = static_cast<float>(v_);
  }
  Fault fault_;
  std::int64_t at_step_;
  xplore::EnvSpec spec_, grown_;
  double x_ = 0, v_ = 0, x_max_ = 0;
  std::int64_t steps_ = 0;  // env steps of this instance, across episodes
  std::int64_t episode_steps_ = 0;
  float last_action_ = 0;
  bool in_episode_ = false;
};

Fault fault_named(const std::string& name) {
  if (name == "throw") return Fault::throw_in_step;
  if (name == "nan_observation") return Fault::nan_observation;
  if (name == "inf_reward") return Fault::inf_reward;
  if (name == "grow_observation") return Fault::grow_observation;
  if (name == "nan_measure") return Fault::nan_measure;
  if (name == "jittery_terminates_never_truncates") return Fault::jittery_terminates_never_truncates;
  if (name == "measure_not_saved") return Fault::measure_not_saved;
  return Fault::none;
}

}  // namespace

XPLORE_PLUGIN("faulty", "1.0.0", registry) {
  xplore::ParamSchema schema;
  schema.add_string("fault", "none", "the fault to inject into the actor0 instance")
      .one_of({"none", "throw", "nan_observation", "inf_reward", "grow_observation", "nan_measure", "hang_factory",
               "jittery_terminates_never_truncates", "measure_not_saved"});
  schema.add_int("at_step", 150, "the actor0 instance's env step at which the fault happens").at_least(1);
  schema.add_real("hang_s", 30, "how long the factory hangs (fault = hang_factory)").range(0, 3600);
  registry.add_env("fault/Faulty-v0", "a point on a line, with one injected fault", schema,
                   [](const xplore::Params& p, const xplore::EnvContext& ctx) -> std::unique_ptr<xplore::Env> {
                     const std::string fault = p.get_string("fault");
                     if (fault == "hang_factory" && ctx.instance_name == "actor0")
                       std::this_thread::sleep_for(std::chrono::duration<double>(p.get_real("hang_s")));
                     const bool here = ctx.instance_name == "actor0" || fault == "jittery_terminates_never_truncates" ||
                                       fault == "measure_not_saved";
                     return std::make_unique<Faulty>(here ? fault_named(fault) : Fault::none, p.get_int("at_step"));
                   });
}
