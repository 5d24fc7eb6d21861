// SPDX-License-Identifier: MIT
// td3_cem-v1: the learner (critic and actor steps, CEM policy, TD targets, checkpoints).
#include "td3_cem.h"

#include "xplore/nn/parallel.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace xplore::td3_cem {
namespace {

// Layer sizes in -> hidden x layers -> out.
std::vector<int> layer_sizes(int in, int hidden, int layers, int out) {
  std::vector<int> sizes{in};
  for (int l = 0; l < layers; ++l) sizes.push_back(hidden);
  sizes.push_back(out);
  return sizes;
}

const ChoiceNames<PolicyKind> kPolicyNames = {{"cem", PolicyKind::cem}, {"actor", PolicyKind::actor}};
const char* policy_name(PolicyKind p) { return choice_name(kPolicyNames, p); }

// Rejects action spaces the learner cannot drive, saying what it found.
void check_spec(const EnvSpec& spec) {
  const std::string where = std::string(kComponentId) + ": ";
  if (!spec.action.is_box())
    throw std::invalid_argument(where + "needs a Box action space, but the env's action space is " +
                                spec.action.describe() + "; use a discrete learner (ddqn) for it");
  if (spec.action.dim() == 0) throw std::invalid_argument(where + "the action space has no dimensions");
  if (spec.observation.dim() == 0) throw std::invalid_argument(where + "the observation space has no dimensions");
  const auto& lo = spec.action.low();
  const auto& hi = spec.action.high();
  for (std::size_t j = 0; j < lo.size(); ++j) {
    if (!std::isfinite(lo[j]) || !std::isfinite(hi[j]) || !(lo[j] < hi[j]))
      throw std::invalid_argument(where + "needs finite action bounds with low < high, but dimension " +
                                  std::to_string(j) + " of " + spec.action.describe() + " is [" +
                                  std::to_string(lo[j]) + ", " + std::to_string(hi[j]) + "]");
  }
}

}  // namespace

// ---- parameters ---------------------------------------------------------------------

const ConfigSchema<Config>& config_schema() {
  static const ConfigSchema<Config> schema = [] {
    ConfigSchema<Config> s;
    s.add("hidden", &Config::hidden, "units in each hidden layer of the critics (and the actor)").range(1, 8192);
    s.add("layers", &Config::layers, "number of hidden layers (ReLU) of the critics (and the actor)").range(1, 16);
    s.add("lr", &Config::lr, "Adam learning rate of both critics").range(1e-9, 1.0);
    s.add("actor_lr", &Config::actor_lr, "Adam learning rate of the actor (policy = \"actor\" only)").range(1e-9, 1.0);
    s.add("gamma", &Config::gamma, "discount factor").range(0.0, 1.0);
    s.add("tau", &Config::tau, "polyak factor of the soft target updates: target += tau (online - target)")
        .range(0.0, 1.0);
    s.add("policy_delay", &Config::policy_delay, "critic steps per target update (and actor step)").range(1, 1000000);
    s.add("target_noise", &Config::target_noise,
          "std of the Gaussian smoothing noise on the target action (normalised units)")
        .range(0.0, 10.0);
    s.add("target_noise_clip", &Config::target_noise_clip, "the smoothing noise is clipped to +-this (normalised units)")
        .range(0.0, 10.0);
    s.add("cem_samples", &Config::cem_samples, "CEM candidates per state and iteration").range(1, 65536);
    s.add("cem_elites", &Config::cem_elites, "CEM elites that refit the sampling Gaussian (at most cem_samples)")
        .range(1, 65536);
    s.add("cem_iterations", &Config::cem_iterations, "CEM iterations").range(1, 1000);
    s.add_choice("policy", &Config::policy, kPolicyNames,
                 "\"cem\": CEM over Q1 (QT-Opt/CGP); \"actor\": a tanh actor network (plain TD3)");
    s.check([](const Config& c) {
      if (c.cem_elites > c.cem_samples)
        throw ParamError("cem_elites", "cem_elites (" + std::to_string(c.cem_elites) +
                                           ") must not exceed cem_samples (" + std::to_string(c.cem_samples) + ")");
    });
    return s;
  }();
  return schema;
}

std::unique_ptr<Learner> make_learner(const Params& params, const LearnerContext& ctx) {
  return std::make_unique<Td3Cem>(config_from_params(params), ctx);
}

// ---- construction -------------------------------------------------------------------

Td3Cem::Td3Cem(const Config& config, const LearnerContext& ctx) : config_(config), name_(ctx.name) {
  check_spec(ctx.spec);
  obs_dim_ = static_cast<int>(ctx.spec.observation.dim());
  act_dim_ = static_cast<int>(ctx.spec.action.dim());

  // affine map between normalised [-1, 1] and the env's bounds
  act_low_ = ctx.spec.action.low();
  act_high_ = ctx.spec.action.high();
  act_offset_.resize(act_dim_);
  act_scale_.resize(act_dim_);
  for (int j = 0; j < act_dim_; ++j) {
    const float lo = act_low_[j], hi = act_high_[j];
    act_offset_[j] = 0.5f * (hi + lo);
    act_scale_[j] = 0.5f * (hi - lo);
  }

  // networks, each from its own named stream so options never shift the others
  const Rng init = ctx.rng.derive("init");
  const auto critic_sizes = layer_sizes(obs_dim_ + act_dim_, config_.hidden, config_.layers, 1);
  const nn::AdamConfig critic_adam{.lr = config_.lr};
  for (int i = 0; i < 2; ++i) {
    critics_[i] = nn::Mlp(critic_sizes, nn::Activation::relu);
    Rng r = init.derive(i == 0 ? "q1" : "q2");
    critics_[i].init(r);
    target_critics_[i] = nn::Mlp(critic_sizes, nn::Activation::relu);
    target_critics_[i].copy_from(critics_[i]);
    critic_opts_[i] = nn::Adam(critics_[i].num_params(), critic_adam);
  }
  // every network's matrix products share the run's thread budget; the twin critics'
  // independent steps also run side by side on it
  threads_ = std::max(1, ctx.threads);
  for (int i = 0; i < 2; ++i) {
    critics_[i].set_threads(threads_);
    target_critics_[i].set_threads(threads_);
    critic_opts_[i].set_threads(threads_);
  }
  if (config_.policy == PolicyKind::actor) {
    const auto actor_sizes = layer_sizes(obs_dim_, config_.hidden, config_.layers, act_dim_);
    actor_ = nn::Mlp(actor_sizes, nn::Activation::relu, nn::Activation::tanh);
    Rng r = init.derive("actor");
    actor_.init(r);
    target_actor_ = nn::Mlp(actor_sizes, nn::Activation::relu, nn::Activation::tanh);
    target_actor_.copy_from(actor_);
    actor_opt_ = nn::Adam(actor_.num_params(), nn::AdamConfig{.lr = config_.actor_lr});
    actor_.set_threads(threads_);
    target_actor_.set_threads(threads_);
    actor_opt_.set_threads(threads_);
  }

  cem_ = nn::Cem(act_dim_, nn::CemConfig{.samples = config_.cem_samples,
                                          .elites = config_.cem_elites,
                                          .iterations = config_.cem_iterations});
  cem_.set_threads(threads_);
  act_cem_rng_ = ctx.rng.derive("act_cem");
  target_cem_rng_ = ctx.rng.derive("target_cem");
  td_cem_rng_ = ctx.rng.derive("td_cem");
  noise_rng_ = ctx.rng.derive("noise");

  act_norm_.resize(act_dim_);
}

// ---- action units -------------------------------------------------------------------

void Td3Cem::to_env_units(const float* normalised, float* env) const {
  for (int j = 0; j < act_dim_; ++j) {
    const float a = std::clamp(normalised[j], -1.0f, 1.0f);
    env[j] = std::clamp(act_offset_[j] + act_scale_[j] * a, act_low_[j], act_high_[j]);
  }
}

void Td3Cem::to_normalised(const float* env, float* normalised) const {
  for (int j = 0; j < act_dim_; ++j)
    normalised[j] = std::clamp((env[j] - act_offset_[j]) / act_scale_[j], -1.0f, 1.0f);
}

// ---- acting -------------------------------------------------------------------------

void Td3Cem::act(std::span<const float> obs, ActMode mode, std::span<float> action) {
  (void)mode;  // behaviour is the greedy policy; explorers add the noise
  if (obs.size() != static_cast<std::size_t>(obs_dim_) || action.size() != static_cast<std::size_t>(act_dim_))
    throw std::invalid_argument(std::string(kComponentId) + ": act expects an observation of " +
                                std::to_string(obs_dim_) + " and an action of " + std::to_string(act_dim_) +
                                " floats, got " + std::to_string(obs.size()) + " and " +
                                std::to_string(action.size()));
  if (config_.policy == PolicyKind::actor) {
    const auto a = actor_.forward(obs.data(), 1);
    std::copy(a.begin(), a.begin() + act_dim_, act_norm_.begin());
  } else {
    // CEM's samples come from a stream keyed by the observation itself: the greedy policy
    // is a pure function of the networks and the observation, so evaluation episodes
    // (or any other act() call) never shift the numbers of training
    const std::string_view bytes(reinterpret_cast<const char*>(obs.data()), obs.size_bytes());
    Rng per_obs = act_cem_rng_.derive(hash_name(bytes));
    // the CEM objective: Q1 of each candidate at the state, the state part of Q1's first
    // layer done once
    cem_.maximize_critic(1, per_obs, critics_[0], obs.data(), act_norm_.data());
  }
  to_env_units(act_norm_.data(), action.data());
}

// ---- targets ------------------------------------------------------------------------

void Td3Cem::check_batch(const Batch& batch, const char* what) const {
  if (batch.obs_dim() != static_cast<std::size_t>(obs_dim_) || batch.act_dim() != static_cast<std::size_t>(act_dim_))
    throw std::invalid_argument(std::string(kComponentId) + ": " + what + " expects a batch with obs_dim " +
                                std::to_string(obs_dim_) + " and act_dim " + std::to_string(act_dim_) + ", got " +
                                std::to_string(batch.obs_dim()) + " and " + std::to_string(batch.act_dim()));
}

void Td3Cem::reserve_rows(int rows) {
  // resize never shrinks capacity, so a warm learner allocates nothing here
  const std::size_t n = static_cast<std::size_t>(rows);
  const std::size_t in = static_cast<std::size_t>(obs_dim_ + act_dim_);
  critic_in_.resize(n * in);
  target_in_.resize(n * in);
  dx_.resize(n * in);
  next_act_.resize(n * act_dim_);
  batch_act_.resize(n * act_dim_);
  da_.resize(n * act_dim_);
  y_.resize(n);
  for (auto& dy : dy_) dy.resize(n);
}

void Td3Cem::pack_inputs(const float* obs, const float* action, int rows, float* out) const {
  const int in = obs_dim_ + act_dim_;
  for (int r = 0; r < rows; ++r) {
    std::copy(obs + r * obs_dim_, obs + (r + 1) * obs_dim_, out + r * in);
    std::copy(action + r * act_dim_, action + (r + 1) * act_dim_, out + r * in + obs_dim_);
  }
}

void Td3Cem::pack_batch_inputs(const Batch& batch) {
  const int rows = static_cast<int>(batch.size());
  for (int r = 0; r < rows; ++r) to_normalised(batch.action_data() + r * act_dim_, batch_act_.data() + r * act_dim_);
  pack_inputs(batch.obs_data(), batch_act_.data(), rows, critic_in_.data());
}

void Td3Cem::next_actions(const float* next_obs, int rows, Rng& cem_rng, float* out) {
  if (config_.policy == PolicyKind::actor) {
    const auto a = target_actor_.forward(next_obs, rows);
    std::copy(a.begin(), a.begin() + static_cast<std::ptrdiff_t>(rows) * act_dim_, out);
  } else {
    // one CEM problem per batch row, over the target Q1
    cem_.maximize_critic(rows, cem_rng, target_critics_[0], next_obs, out);
  }
}

void Td3Cem::target_actions(const float* next_obs, int rows, float* out) {
  next_actions(next_obs, rows, td_cem_rng_, out);
}

void Td3Cem::compute_targets(const Batch& batch, bool smooth, Rng& cem_rng) {
  const int rows = static_cast<int>(batch.size());
  next_actions(batch.next_obs_data(), rows, cem_rng, next_act_.data());

  // target policy smoothing: clipped Gaussian noise, then back into [-1, 1]
  if (smooth) {
    const float clip = config_.target_noise_clip;
    for (float& a : std::span(next_act_.data(), static_cast<std::size_t>(rows) * act_dim_)) {
      const float eps = std::clamp(config_.target_noise * noise_rng_.normal(), -clip, clip);
      a = std::clamp(a + eps, -1.0f, 1.0f);
    }
  }

  // clipped double Q at the next actions
  pack_inputs(batch.next_obs_data(), next_act_.data(), rows, target_in_.data());
  std::span<const float> q[2];
  auto target_q = [&](int i, int) { q[i] = target_critics_[i].forward(target_in_.data(), rows); };
  nn::parallel_for(threads_, 2, target_q);
  const auto q1 = q[0], q2 = q[1];
  const auto reward = batch.reward();
  const auto terminated = batch.terminated();
  for (int r = 0; r < rows; ++r)
    y_[r] = reward[r] + config_.gamma * (1.0f - terminated[r]) * std::min(q1[r], q2[r]);
}

// ---- training -----------------------------------------------------------------------

Td3Cem::CriticStep Td3Cem::critic_step(int i, int rows) {
  nn::Mlp& net = critics_[i];
  std::vector<float>& dy = dy_[i];
  net.zero_grad();
  const auto q = net.forward(critic_in_.data(), rows);
  // mean squared error and its gradient
  double loss = 0, q_sum = 0;
  const float scale = 2.0f / static_cast<float>(rows);
  for (int r = 0; r < rows; ++r) {
    const float d = q[r] - y_[r];
    loss += static_cast<double>(d) * d;
    q_sum += q[r];
    dy[r] = scale * d;
  }
  net.backward(dy.data());
  critic_opts_[i].step(net.params(), net.grads());
  return {static_cast<float>(loss / rows), q_sum / rows};
}

float Td3Cem::actor_step(const float* obs, int rows) {
  // a = pi(s), then Q1(s, a); loss = -mean Q1
  const auto a = actor_.forward(obs, rows);
  pack_inputs(obs, a.data(), rows, critic_in_.data());
  nn::Mlp& q1 = critics_[0];
  q1.zero_grad();
  const auto q = q1.forward(critic_in_.data(), rows);
  double q_sum = 0;
  for (int r = 0; r < rows; ++r) q_sum += q[r];
  std::vector<float>& dy = dy_[0];
  std::fill(dy.begin(), dy.begin() + rows, -1.0f / static_cast<float>(rows));

  // dL/da through the critic (its own gradients are discarded), then through the actor
  q1.backward(dy.data(), dx_.data());
  q1.zero_grad();
  const int in = obs_dim_ + act_dim_;
  for (int r = 0; r < rows; ++r)
    std::copy(dx_.data() + r * in + obs_dim_, dx_.data() + (r + 1) * in, da_.data() + r * act_dim_);
  actor_.zero_grad();
  actor_.backward(da_.data());
  actor_opt_.step(actor_.params(), actor_.grads());
  return static_cast<float>(-q_sum / rows);
}

void Td3Cem::update(const Batch& batch) {
  check_batch(batch, "update");
  const int rows = static_cast<int>(batch.size());
  if (rows == 0) return;
  reserve_rows(rows);

  // targets first (they read only target networks), then both critics on [s, a]
  compute_targets(batch, /*smooth=*/true, target_cem_rng_);
  pack_batch_inputs(batch);
  CriticStep steps[2];
  auto step = [&](int i, int) { steps[i] = critic_step(i, rows); };
  nn::parallel_for(threads_, 2, step);
  critic_loss_.add(0.5f * (steps[0].loss + steps[1].loss));
  q_mean_.add(steps[0].q_mean);
  ++updates_;

  // delayed: the actor step and the soft target updates
  if (updates_ % static_cast<std::uint64_t>(config_.policy_delay) == 0) {
    if (config_.policy == PolicyKind::actor) {
      actor_loss_.add(actor_step(batch.obs_data(), rows));
      target_actor_.soft_update_from(actor_, config_.tau);
    }
    auto soft_update = [&](int i, int) { target_critics_[i].soft_update_from(critics_[i], config_.tau); };
    nn::parallel_for(threads_, 2, soft_update);
  }
}

void Td3Cem::td_error(const Batch& batch, std::span<float> out) {
  check_batch(batch, "td_error");
  const int rows = static_cast<int>(batch.size());
  if (out.size() != batch.size())
    throw std::invalid_argument(std::string(kComponentId) + ": td_error needs an output of " +
                                std::to_string(rows) + " floats, got " + std::to_string(out.size()));
  if (rows == 0) return;
  reserve_rows(rows);
  compute_targets(batch, /*smooth=*/false, td_cem_rng_);
  pack_batch_inputs(batch);
  const auto q = critics_[0].forward(critic_in_.data(), rows);
  for (int r = 0; r < rows; ++r) out[r] = q[r] - y_[r];
}

// ---- reporting and checkpoints ------------------------------------------------------

void Td3Cem::report(Metrics& out) {
  out.add("critic_loss", critic_loss_.mean_or_nan());
  out.add("q_mean", q_mean_.mean_or_nan());
  if (config_.policy == PolicyKind::actor) out.add("actor_loss", actor_loss_.mean_or_nan());
  critic_loss_.reset();
  q_mean_.reset();
  actor_loss_.reset();
}

void Td3Cem::save(ArchiveWriter& out) const {
  out.put_string("policy", policy_name(config_.policy));
  critics_[0].save(out, "q1");
  critics_[1].save(out, "q2");
  target_critics_[0].save(out, "q1_target");
  target_critics_[1].save(out, "q2_target");
  critic_opts_[0].save(out, "q1_adam");
  critic_opts_[1].save(out, "q2_adam");
  if (config_.policy == PolicyKind::actor) {
    actor_.save(out, "actor");
    target_actor_.save(out, "actor_target");
    actor_opt_.save(out, "actor_adam");
  }
  out.put_u64("updates", updates_);
  out.put_rng("rng_act_cem", act_cem_rng_);
  out.put_rng("rng_target_cem", target_cem_rng_);
  out.put_rng("rng_td_cem", td_cem_rng_);
  out.put_rng("rng_noise", noise_rng_);
  critic_loss_.save(out, "critic_loss");
  q_mean_.save(out, "q_mean");
  actor_loss_.save(out, "actor_loss");
}

void Td3Cem::load(const ArchiveReader& in) {
  const std::string policy = in.get_string("policy");
  if (policy != policy_name(config_.policy))
    throw ArchiveError(std::string(kComponentId) + ": checkpoint was saved with policy \"" + policy +
                       "\", this learner has policy \"" + policy_name(config_.policy) + "\"");
  critics_[0].load(in, "q1");
  critics_[1].load(in, "q2");
  target_critics_[0].load(in, "q1_target");
  target_critics_[1].load(in, "q2_target");
  critic_opts_[0].load(in, "q1_adam");
  critic_opts_[1].load(in, "q2_adam");
  if (config_.policy == PolicyKind::actor) {
    actor_.load(in, "actor");
    target_actor_.load(in, "actor_target");
    actor_opt_.load(in, "actor_adam");
  }
  updates_ = in.get_u64("updates");
  in.get_rng("rng_act_cem", act_cem_rng_);
  in.get_rng("rng_target_cem", target_cem_rng_);
  in.get_rng("rng_td_cem", td_cem_rng_);
  in.get_rng("rng_noise", noise_rng_);
  critic_loss_.load(in, "critic_loss");
  q_mean_.load(in, "q_mean");
  actor_loss_.load(in, "actor_loss");
}

}  // namespace xplore::td3_cem
