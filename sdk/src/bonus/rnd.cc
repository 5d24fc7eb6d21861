// SPDX-License-Identifier: MIT
// Random network distillation: the fixed target, the trained predictor, the observation
// normaliser and the intrinsic-return scale.
#include "xplore/bonus/rnd.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace xplore::bonus {
namespace {

std::vector<int> layer_sizes(std::size_t obs_dim, const RndConfig& c) {
  std::vector<int> sizes{static_cast<int>(obs_dim)};
  for (int l = 0; l < c.layers; ++l) sizes.push_back(c.hidden);
  sizes.push_back(c.output);
  return sizes;
}

// He-uniform weights (bound sqrt(6 / fan_in)) on the hidden layers, LeCun-uniform
// (sqrt(3 / fan_in)) on the output layer: unit-scale outputs through ReLUs. Biases are
// uniform in +-1/sqrt(fan_in), not zero, so that the mean observation (a normalised 0)
// is not a point where both networks start out agreeing exactly.
void init_network(nn::Mlp& net, Rng rng) {
  const auto& sizes = net.sizes();
  const int layers = static_cast<int>(sizes.size()) - 1;
  for (int l = 0; l < layers; ++l) {
    const float gain = l + 1 < layers ? 6.0f : 3.0f;
    const float bound = std::sqrt(gain / static_cast<float>(sizes[l]));
    for (float& w : net.weight(l)) w = rng.uniform(-bound, bound);
    const float bias_bound = 1.0f / std::sqrt(static_cast<float>(sizes[l]));
    for (float& b : net.bias(l)) b = rng.uniform(-bias_bound, bias_bound);
  }
}

void check_config(std::size_t obs_dim, const RndConfig& c) {
  if (obs_dim == 0) throw std::invalid_argument("RndBonus: observations must have at least one float");
  if (c.hidden <= 0 || c.layers <= 0 || c.output <= 0)
    throw std::invalid_argument("RndBonus: expected positive hidden, layers and output, got " +
                                std::to_string(c.hidden) + ", " + std::to_string(c.layers) + ", " +
                                std::to_string(c.output));
  if (!(c.lr > 0.0f)) throw std::invalid_argument("RndBonus: the learning rate must be positive");
  if (!(c.obs_clip > 0.0f)) throw std::invalid_argument("RndBonus: obs_clip must be positive");
}

}  // namespace

ConfigSchema<RndConfig> rnd_config_schema(const std::string& prefix) {
  ConfigSchema<RndConfig> s;
  s.add(prefix + "hidden", &RndConfig::hidden, "units per hidden layer of RND's target and predictor networks")
      .range(1, 8192);
  s.add(prefix + "layers", &RndConfig::layers, "hidden layers of RND's target and predictor networks").range(1, 16);
  s.add(prefix + "output", &RndConfig::output, "width of the embedding RND's target and predictor output")
      .range(1, 8192);
  s.add(prefix + "lr", &RndConfig::lr, "Adam learning rate of RND's predictor").range(1e-9, 1.0);
  s.add(prefix + "obs_clip", &RndConfig::obs_clip, "RND's normalised observations are clipped to [-obs_clip, obs_clip]")
      .range(1e-3, 1e6);
  return s;
}

struct RndBonus::Impl {
  std::size_t obs_dim_ = 0;
  RndConfig config_;
  nn::Mlp target_, predictor_;
  nn::Adam optimizer_;
  RunningMeanStd obs_stats_;
  std::vector<float> input_, diff_;  // scratch: normalised rows, prediction residuals
};

XPLORE_PIMPL_MEMBERS_DEFAULT(RndBonus);

RndBonus::RndBonus(std::size_t obs_dim, const RndConfig& config, Rng rng) {
  check_config(obs_dim, config);
  Impl& self = *impl_;
  self.obs_dim_ = obs_dim;
  self.config_ = config;
  self.obs_stats_ = RunningMeanStd(obs_dim);
  self.target_ = nn::Mlp(layer_sizes(obs_dim, config), nn::Activation::relu);
  self.predictor_ = nn::Mlp(layer_sizes(obs_dim, config), nn::Activation::relu);
  init_network(self.target_, rng.derive("target"));
  init_network(self.predictor_, rng.derive("predictor"));
  self.target_.set_threads(std::max(1, config.threads));
  self.predictor_.set_threads(std::max(1, config.threads));
  nn::AdamConfig adam;
  adam.lr = config.lr;
  self.optimizer_ = nn::Adam(self.predictor_.num_params(), adam);
  self.optimizer_.set_threads(config.threads);
}

std::size_t RndBonus::obs_dim() const { return impl_->obs_dim_; }
const RndConfig& RndBonus::config() const { return impl_->config_; }
const RunningMeanStd& RndBonus::obs_stats() const { return impl_->obs_stats_; }
const nn::Mlp& RndBonus::target() const { return impl_->target_; }
const nn::Mlp& RndBonus::predictor() const { return impl_->predictor_; }
std::uint64_t RndBonus::train_steps() const { return impl_->optimizer_.steps(); }

void RndBonus::observe(std::span<const float> obs) {
  Impl& self = *impl_;
  if (obs.size() != self.obs_dim_)
    throw std::invalid_argument("RndBonus::observe: expected " + std::to_string(self.obs_dim_) + " floats, got " +
                                std::to_string(obs.size()));
  self.obs_stats_.update(obs.data(), 1);
}

void RndBonus::observe(const float* obs, std::size_t rows) { impl_->obs_stats_.update(obs, rows); }

void RndBonus::normalize(const float* obs, std::size_t rows, float* out) const {
  const Impl& self = *impl_;
  const std::size_t n = rows * self.obs_dim_;
  std::copy(obs, obs + n, out);
  if (n) self.obs_stats_.normalize({out, n}, self.config_.obs_clip);
}

void RndBonus::run(const float* obs, std::size_t rows) {
  Impl& self = *impl_;
  const std::size_t in = rows * self.obs_dim_;
  const std::size_t out = rows * static_cast<std::size_t>(self.config_.output);
  if (self.input_.size() < in) self.input_.resize(in);
  if (self.diff_.size() < out) self.diff_.resize(out);
  normalize(obs, rows, self.input_.data());

  // the two outputs live in separate networks, so both spans stay valid here
  const int n = static_cast<int>(rows);
  const std::span<const float> target = self.target_.forward(self.input_.data(), n);
  const std::span<const float> prediction = self.predictor_.forward(self.input_.data(), n);
  for (std::size_t i = 0; i < out; ++i) self.diff_[i] = prediction[i] - target[i];
}

void RndBonus::error(const float* obs, std::size_t rows, float* out) {
  if (rows == 0) return;
  run(obs, rows);
  const auto width = static_cast<std::size_t>(impl_->config_.output);
  for (std::size_t r = 0; r < rows; ++r) {
    const float* d = impl_->diff_.data() + r * width;
    float sum = 0.0f;
    for (std::size_t i = 0; i < width; ++i) sum += d[i] * d[i];
    out[r] = sum / static_cast<float>(width);
  }
}

float RndBonus::train(const float* obs, std::size_t rows) {
  Impl& self = *impl_;
  if (rows == 0) return 0.0f;
  run(obs, rows);

  // loss = mean over rows and outputs of diff^2; dL/dprediction = 2 diff / (rows x width)
  const std::size_t out = rows * static_cast<std::size_t>(self.config_.output);
  const float grad_scale = 2.0f / static_cast<float>(out);
  double loss = 0.0;
  for (std::size_t i = 0; i < out; ++i) {
    loss += static_cast<double>(self.diff_[i]) * self.diff_[i];
    self.diff_[i] *= grad_scale;
  }
  self.predictor_.zero_grad();
  self.predictor_.backward(self.diff_.data());
  self.optimizer_.step(self.predictor_.params(), self.predictor_.grads());
  return static_cast<float>(loss / static_cast<double>(out));
}

void RndBonus::save(ArchiveWriter& out) const {
  const Impl& self = *impl_;
  self.target_.save(out, "target");
  self.predictor_.save(out, "predictor");
  self.optimizer_.save(out, "adam");
  self.obs_stats_.save(out, "obs_stats");
}

void RndBonus::load(const ArchiveReader& in) {
  Impl& self = *impl_;
  self.target_.load(in, "target");
  self.predictor_.load(in, "predictor");
  self.optimizer_.load(in, "adam");
  self.obs_stats_.load(in, "obs_stats");
}

struct IntrinsicReturnScale::Impl {
  double gamma_ = 0.99;
  std::vector<double> returns_;  // per actor: the discounted intrinsic return of its episode
  RunningMeanStd stats_{1};
};

IntrinsicReturnScale::IntrinsicReturnScale() = default;
XPLORE_PIMPL_MEMBERS_DEFAULT(IntrinsicReturnScale);

IntrinsicReturnScale::IntrinsicReturnScale(int actors, double gamma) {
  if (actors <= 0) throw std::invalid_argument("IntrinsicReturnScale: expected at least one actor");
  if (!(gamma >= 0.0 && gamma <= 1.0))
    throw std::invalid_argument("IntrinsicReturnScale: gamma must lie in [0, 1], got " + std::to_string(gamma));
  impl_->gamma_ = gamma;
  impl_->returns_.assign(static_cast<std::size_t>(actors), 0.0);
}

double IntrinsicReturnScale::stddev() const { return impl_->stats_.stddev(0); }
double IntrinsicReturnScale::current_return(int actor) const {
  return impl_->returns_.at(static_cast<std::size_t>(actor));
}
double IntrinsicReturnScale::count() const { return impl_->stats_.count(); }

void IntrinsicReturnScale::add(int actor, double reward, bool episode_end) {
  Impl& self = *impl_;
  double& ret = self.returns_.at(static_cast<std::size_t>(actor));
  ret = self.gamma_ * ret + reward;
  const float value = static_cast<float>(ret);
  self.stats_.update(&value, 1);
  if (episode_end) ret = 0.0;
}

double IntrinsicReturnScale::scale() const {
  if (impl_->stats_.count() < 2) return 1.0;
  return impl_->stats_.stddev(0) + 1e-8;
}

void IntrinsicReturnScale::save(ArchiveWriter& out, std::string_view name) const {
  ArchiveWriter w = out.scope(name);
  w.put_doubles("returns", impl_->returns_);
  impl_->stats_.save(w, "stats");
}

void IntrinsicReturnScale::load(const ArchiveReader& in, std::string_view name) {
  const ArchiveReader r = in.scope(name);
  r.get_doubles("returns", impl_->returns_);
  impl_->stats_.load(r, "stats");
}

}  // namespace xplore::bonus
