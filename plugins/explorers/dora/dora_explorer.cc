// SPDX-License-Identifier: MIT
// dora-v1: E-values learned SARSA-style with zero reward; the bonus counts visits as -ln E.
#include "dora_explorer.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace xplore::dora {
namespace {

// log(1 + exp(x)) without overflow
double softplus(double x) { return x > 0 ? x + std::log1p(std::exp(-x)) : std::log1p(std::exp(x)); }

double sigmoid(double z) { return 1.0 / (1.0 + std::exp(-z)); }

void append(std::vector<float>& to, const float* from, std::size_t n) { to.insert(to.end(), from, from + n); }

}  // namespace

// ---- the SARSA memory ----

SarsaMemory::SarsaMemory(std::size_t capacity, std::size_t obs_dim, std::size_t act_dim)
    : capacity_(capacity), obs_dim_(obs_dim), act_dim_(act_dim) {
  if (capacity == 0) throw std::invalid_argument("dora-v1: the SARSA memory needs a positive capacity");
}

void SarsaMemory::add(const float* obs, const float* action, const float* next_obs, const float* next_action,
                      bool terminal) {
  const float flag = terminal ? 1.0f : 0.0f;
  if (size_ < capacity_) {
    // still filling: storage grows (amortised), it is never reallocated once full
    append(obs_, obs, obs_dim_);
    append(action_, action, act_dim_);
    append(next_obs_, next_obs, obs_dim_);
    append(next_action_, next_action, act_dim_);
    terminal_.push_back(flag);
    ++size_;
    next_ = size_ % capacity_;
    return;
  }
  std::copy(obs, obs + obs_dim_, obs_.begin() + next_ * obs_dim_);
  std::copy(action, action + act_dim_, action_.begin() + next_ * act_dim_);
  std::copy(next_obs, next_obs + obs_dim_, next_obs_.begin() + next_ * obs_dim_);
  std::copy(next_action, next_action + act_dim_, next_action_.begin() + next_ * act_dim_);
  terminal_[next_] = flag;
  next_ = (next_ + 1) % capacity_;
}

void SarsaMemory::get(std::size_t i, float* obs, float* action, float* next_obs, float* next_action,
                      float* terminal) const {
  std::copy_n(obs_.begin() + i * obs_dim_, obs_dim_, obs);
  std::copy_n(action_.begin() + i * act_dim_, act_dim_, action);
  std::copy_n(next_obs_.begin() + i * obs_dim_, obs_dim_, next_obs);
  std::copy_n(next_action_.begin() + i * act_dim_, act_dim_, next_action);
  *terminal = terminal_[i];
}

void SarsaMemory::save(ArchiveWriter& out, std::string_view name) const {
  ArchiveWriter w = out.scope(name);
  w.put_u64("capacity", capacity_);
  w.put_u64("obs_dim", obs_dim_);
  w.put_u64("act_dim", act_dim_);
  w.put_u64("size", size_);
  w.put_u64("next", next_);
  w.put_floats("obs", obs_);
  w.put_floats("action", action_);
  w.put_floats("next_obs", next_obs_);
  w.put_floats("next_action", next_action_);
  w.put_floats("terminal", terminal_);
}

void SarsaMemory::load(const ArchiveReader& in, std::string_view name) {
  // read and check everything before changing anything
  const ArchiveReader r = in.scope(name);
  const std::uint64_t capacity = r.get_u64("capacity"), obs_dim = r.get_u64("obs_dim"), act_dim = r.get_u64("act_dim");
  if (capacity != capacity_ || obs_dim != obs_dim_ || act_dim != act_dim_)
    throw ArchiveError("dora-v1: the checkpoint's SARSA memory has capacity " + std::to_string(capacity) + ", obs " +
                       std::to_string(obs_dim) + ", action " + std::to_string(act_dim) + "; this explorer has " +
                       std::to_string(capacity_) + ", " + std::to_string(obs_dim_) + ", " + std::to_string(act_dim_));
  const std::uint64_t size = r.get_u64("size"), next = r.get_u64("next");
  std::vector<float> obs = r.get_float_vector("obs"), action = r.get_float_vector("action"),
                     next_obs = r.get_float_vector("next_obs"), next_action = r.get_float_vector("next_action"),
                     terminal = r.get_float_vector("terminal");
  if (size > capacity_ || next >= std::max<std::uint64_t>(capacity_, 1) || terminal.size() != size ||
      obs.size() != size * obs_dim_ || action.size() != size * act_dim_ || next_obs.size() != obs.size() ||
      next_action.size() != action.size())
    throw ArchiveError("dora-v1: the checkpoint's SARSA memory holds columns of inconsistent lengths");
  size_ = size;
  next_ = next;
  obs_ = std::move(obs);
  action_ = std::move(action);
  next_obs_ = std::move(next_obs);
  next_action_ = std::move(next_action);
  terminal_ = std::move(terminal);
}

// ---- the explorer ----

const ConfigSchema<DoraExplorer::Config>& DoraExplorer::config_schema() {
  static const ConfigSchema<Config> schema = [] {
    ConfigSchema<Config> s;
    s.add("beta", &Config::beta, "bonus scale: the learner trains on r + beta / sqrt(-ln E(s, a) + 0.01)")
        .at_least(0.0);
    s.add("gamma_e", &Config::gamma_e,
          "discount of the E-values: E(s, a) <- gamma_e E'(s', a'), 0 at terminal transitions")
        .range(0.0, 1.0);
    s.add("hidden", &Config::hidden, "units per hidden layer of the E network").range(1, 4096);
    s.add("layers", &Config::layers, "hidden layers of the E network").range(1, 8);
    s.add("lr", &Config::lr, "Adam learning rate of the E network").range(1e-8, 1.0);
    s.add("tau", &Config::tau, "soft-update rate of the target E network that gives E'; 1 bootstraps from E itself")
        .range(1e-6, 1.0);
    s.add("e_init", &Config::e_init, "E at the start: the output bias is logit(e_init), so every E starts near it")
        .range(0.5, 0.999999);
    s.add("normalize_obs", &Config::normalize_obs, "feed E observations normalised by their running mean and std");
    s.add("obs_clip", &Config::obs_clip, "normalised observations are clipped to [-obs_clip, obs_clip]")
        .range(1e-3, 1e6);
    s.add("memory", &Config::memory, "capacity of the (s, a, s', a') memory E is trained on").range(1, 1LL << 32);
    s.add("batch_size", &Config::batch_size,
          "rows of each E step, drawn from the memory; 0 uses the learner's batch size")
        .at_least(0);
    s.include(ActionNoise::config_schema(), [](Config& c) -> NoiseConfig& { return c.noise; });
    return s;
  }();
  return schema;
}

namespace {

// floats of an encoded action: one-hot for Discrete, one per dimension for a Box
std::size_t encoded_action_dim(const Space& action) {
  return action.is_discrete() ? static_cast<std::size_t>(action.n()) : action.dim();
}

std::vector<int> layer_sizes(std::size_t input_dim, const DoraExplorer::Config& c) {
  std::vector<int> sizes{static_cast<int>(input_dim)};
  for (int l = 0; l < c.layers; ++l) sizes.push_back(c.hidden);
  sizes.push_back(1);
  return sizes;
}

}  // namespace

DoraExplorer::DoraExplorer(Config config, const ExplorerContext& context)
    : config_(config),
      obs_dim_(context.spec.observation.box_dim("dora-v1", "observation")),
      act_dim_(context.spec.action.dim()),
      input_dim_(obs_dim_ + encoded_action_dim(context.spec.action)),
      action_space_(context.spec.action),
      discrete_(context.spec.action.is_discrete()),
      noise_(config.noise, context.spec.action, context.learner, context.rng.derive("act")),
      obs_stats_(obs_dim_),
      memory_(config.memory, obs_dim_, act_dim_),
      sample_rng_(context.rng.derive("sample")),
      train_rng_(context.rng.derive("train")),
      pending_obs_(obs_dim_),
      pending_action_(act_dim_),
      pending_next_obs_(obs_dim_) {
  if (!(config_.e_init > 0.0 && config_.e_init < 1.0))
    throw ParamError("e_init", "e_init must lie strictly between 0 and 1, got " + std::to_string(config_.e_init));
  if (!(config_.tau > 0.0 && config_.tau <= 1.0))
    throw ParamError("tau", "tau must lie in (0, 1], got " + std::to_string(config_.tau));
  if (config_.hidden <= 0 || config_.layers <= 0)
    throw std::invalid_argument("dora-v1: hidden and layers must be positive");
  if (config_.batch_size == 0) config_.batch_size = context.batch_size;
  if (config_.batch_size == 0) throw std::invalid_argument("dora-v1: batch_size is 0 and the context gives none");

  // E = sigmoid(logit); the output bias starts at logit(e_init), so E starts near e_init
  e_net_ = nn::Mlp(layer_sizes(input_dim_, config_), nn::Activation::relu);
  Rng init_rng = context.rng.derive("e_net");
  e_net_.init(init_rng);
  const int last = static_cast<int>(e_net_.sizes().size()) - 2;
  e_net_.bias(last)[0] = static_cast<float>(std::log(config_.e_init / (1.0 - config_.e_init)));
  e_target_ = nn::Mlp(layer_sizes(input_dim_, config_), nn::Activation::relu);
  e_target_.copy_from(e_net_);
  e_net_.set_threads(std::max(1, context.threads));
  e_target_.set_threads(std::max(1, context.threads));
  nn::AdamConfig adam;
  adam.lr = static_cast<float>(config_.lr);
  adam_ = nn::Adam(e_net_.num_params(), adam);
  adam_.set_threads(context.threads);

  // scratch for one E step
  const std::size_t b = config_.batch_size;
  obs_rows_.resize(b * obs_dim_);
  next_obs_rows_.resize(b * obs_dim_);
  act_rows_.resize(b * act_dim_);
  next_act_rows_.resize(b * act_dim_);
  terminal_rows_.resize(b);
  input_.resize(b * input_dim_);
  next_input_.resize(b * input_dim_);
  target_.resize(b);
  grad_.resize(b);
  values_.resize(b);
}

void DoraExplorer::encode(const float* obs, const float* action, std::size_t rows, float* out) const {
  const auto& low = action_space_.low();
  const auto& high = action_space_.high();
  for (std::size_t r = 0; r < rows; ++r) {
    float* row = out + r * input_dim_;
    std::copy_n(obs + r * obs_dim_, obs_dim_, row);
    if (config_.normalize_obs) obs_stats_.normalize({row, obs_dim_}, static_cast<float>(config_.obs_clip));
    float* a = row + obs_dim_;
    if (discrete_) {
      // one-hot of the index
      const auto n = static_cast<std::int64_t>(action_space_.n());
      const auto index = std::clamp(static_cast<std::int64_t>(action[r]), std::int64_t{0}, n - 1);
      std::fill_n(a, n, 0.0f);
      a[index] = 1.0f;
    } else {
      // the action rescaled from its box to [-1, 1]
      for (std::size_t i = 0; i < act_dim_; ++i) {
        const float mid = 0.5f * (high[i] + low[i]);
        const float half = 0.5f * (high[i] - low[i]);
        a[i] = (action[r * act_dim_ + i] - mid) / half;
      }
    }
  }
}

void DoraExplorer::act(int actor, std::span<const float> obs, std::span<float> action) {
  if (actor != 0) throw std::out_of_range("dora-v1 has one actor (0), asked for actor " + std::to_string(actor));
  noise_.act(obs, action);
}

void DoraExplorer::observe(int actor, const TransitionView& t) {
  if (actor != 0) throw std::out_of_range("dora-v1 has one actor (0), told of actor " + std::to_string(actor));
  if (config_.normalize_obs) obs_stats_.update(t.obs);

  // the waiting transition's next action is this one's action
  if (pending_)
    memory_.add(pending_obs_.data(), pending_action_.data(), pending_next_obs_.data(), t.action.data(), false);
  pending_ = false;

  if (t.terminated) {
    // a true end: its target is 0, no next action needed
    std::fill(pending_action_.begin(), pending_action_.end(), 0.0f);  // stands in for a'
    memory_.add(t.obs.data(), t.action.data(), t.next_obs.data(), pending_action_.data(), true);
  } else if (!t.truncated) {
    std::copy(t.obs.begin(), t.obs.end(), pending_obs_.begin());
    std::copy(t.action.begin(), t.action.end(), pending_action_.begin());
    std::copy(t.next_obs.begin(), t.next_obs.end(), pending_next_obs_.begin());
    pending_ = true;
  }
  // a truncated transition has no a' in its episode: it is left out
}

void DoraExplorer::e_values(const float* obs, const float* action, std::size_t rows, float* out) {
  if (rows == 0) return;
  if (input_.size() < rows * input_dim_) input_.resize(rows * input_dim_);
  encode(obs, action, rows, input_.data());
  const auto logits = e_net_.forward(input_.data(), static_cast<int>(rows));
  for (std::size_t i = 0; i < rows; ++i) out[i] = static_cast<float>(sigmoid(logits[i]));
}

double DoraExplorer::bonus_from_logit(double z, double beta) { return beta / std::sqrt(softplus(-z) + 0.01); }

void DoraExplorer::bonus(const float* obs, const float* action, std::size_t rows, float* out) {
  if (rows == 0) return;
  if (input_.size() < rows * input_dim_) input_.resize(rows * input_dim_);
  encode(obs, action, rows, input_.data());
  const auto logits = e_net_.forward(input_.data(), static_cast<int>(rows));
  for (std::size_t i = 0; i < rows; ++i) out[i] = static_cast<float>(bonus_from_logit(logits[i], config_.beta));
}

void DoraExplorer::make_batch(std::span<ReplayBuffer* const> streams, Batch& batch) {
  if (streams.empty() || streams[0] == nullptr) throw std::invalid_argument("dora-v1: no replay stream");
  sample_uniform(*streams[0], sample_rng_, batch);
  const std::size_t rows = batch.size();
  if (rows == 0) return;
  if (input_.size() < rows * input_dim_) input_.resize(rows * input_dim_);
  encode(batch.obs_data(), batch.action_data(), rows, input_.data());
  const auto logits = e_net_.forward(input_.data(), static_cast<int>(rows));

  // shape: r + beta / sqrt(-ln E(s, a) + 0.01)
  auto reward = batch.reward();
  for (std::size_t i = 0; i < rows; ++i) {
    const double b = bonus_from_logit(logits[i], config_.beta);
    reward[i] += static_cast<float>(b);
    bonus_stats_.add(b);
    e_.add(sigmoid(logits[i]));
  }
}

void DoraExplorer::update(std::span<ReplayBuffer* const> streams) {
  if (memory_.size() == 0) return;  // nothing paired yet
  const std::size_t rows = config_.batch_size;
  const int n = static_cast<int>(rows);
  for (std::size_t r = 0; r < rows; ++r) {
    const auto i = static_cast<std::size_t>(train_rng_.integer(static_cast<std::int64_t>(memory_.size())));
    memory_.get(i, obs_rows_.data() + r * obs_dim_, act_rows_.data() + r * act_dim_,
                next_obs_rows_.data() + r * obs_dim_, next_act_rows_.data() + r * act_dim_, &terminal_rows_[r]);
  }

  // targets: gamma_e E'(s', a') from the target network, 0 where the episode ended
  encode(next_obs_rows_.data(), next_act_rows_.data(), rows, next_input_.data());
  const auto next_logits = e_target_.forward(next_input_.data(), n);
  for (std::size_t r = 0; r < rows; ++r)
    target_[r] = terminal_rows_[r] > 0.5f ? 0.0f : static_cast<float>(config_.gamma_e * sigmoid(next_logits[r]));

  // cross-entropy of sigmoid(logit) against the soft target: its minimum is E = target,
  // and its gradient on the logit, E - target, does not vanish where the sigmoid saturates
  encode(obs_rows_.data(), act_rows_.data(), rows, input_.data());
  const auto logits = e_net_.forward(input_.data(), n);
  double loss = 0.0;
  for (std::size_t r = 0; r < rows; ++r) {
    const double z = logits[r], y = target_[r];
    loss += y * softplus(-z) + (1.0 - y) * softplus(z);
    grad_[r] = static_cast<float>((sigmoid(z) - y) / static_cast<double>(rows));
    target_mean_.add(y);
  }
  e_net_.zero_grad();
  e_net_.backward(grad_.data());
  adam_.step(e_net_.params(), e_net_.grads());
  e_target_.soft_update_from(e_net_, static_cast<float>(config_.tau));
  loss_.add(loss / static_cast<double>(rows));
}

void DoraExplorer::report(Metrics& out) {
  out.add("bonus_mean", bonus_stats_.mean());
  out.add("bonus_max", bonus_stats_.max());
  out.add("e_mean", e_.mean());
  out.add("e_loss", loss_.mean());
  out.add("e_target_mean", target_mean_.mean());
  out.add("memory_size", static_cast<double>(memory_.size()));
  noise_.report(out);
  for (RunningAverage* a : {&bonus_stats_, &e_, &loss_, &target_mean_}) a->reset();
}

void DoraExplorer::save(ArchiveWriter& out) const {
  out.put_string("action_kind", discrete_ ? "discrete" : "box");
  noise_.save(out, "noise");
  e_net_.save(out, "e_net");
  e_target_.save(out, "e_target");
  adam_.save(out, "adam");
  obs_stats_.save(out, "obs_stats");
  memory_.save(out, "memory");
  out.put_u64("pending", pending_ ? 1 : 0);
  out.put_floats("pending_obs", pending_obs_);
  out.put_floats("pending_action", pending_action_);
  out.put_floats("pending_next_obs", pending_next_obs_);
  out.put_rng("sample_rng", sample_rng_);
  out.put_rng("train_rng", train_rng_);
  bonus_stats_.save(out, "bonus");
  e_.save(out, "e");
  loss_.save(out, "e_loss");
  target_mean_.save(out, "e_target_mean");
}

void DoraExplorer::load(const ArchiveReader& in) {
  const std::string kind = in.get_string("action_kind");
  if (kind != (discrete_ ? "discrete" : "box"))
    throw ArchiveError("dora-v1: the checkpoint was written for " + kind + " actions, this explorer has " +
                       (discrete_ ? "discrete" : "box") + " actions");
  noise_.load(in, "noise");
  e_net_.load(in, "e_net");
  e_target_.load(in, "e_target");
  adam_.load(in, "adam");
  obs_stats_.load(in, "obs_stats");
  memory_.load(in, "memory");
  pending_ = in.get_u64("pending") != 0;
  in.get_floats("pending_obs", pending_obs_);
  in.get_floats("pending_action", pending_action_);
  in.get_floats("pending_next_obs", pending_next_obs_);
  in.get_rng("sample_rng", sample_rng_);
  in.get_rng("train_rng", train_rng_);
  bonus_stats_.load(in, "bonus");
  e_.load(in, "e");
  loss_.load(in, "e_loss");
  target_mean_.load(in, "e_target_mean");
}

}  // namespace xplore::dora
