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

RndBonus::RndBonus(std::size_t obs_dim, const RndConfig& config, Rng rng)
    : obs_dim_(obs_dim), config_(config), obs_stats_(obs_dim) {
  check_config(obs_dim, config);
  target_ = nn::Mlp(layer_sizes(obs_dim, config), nn::Activation::relu);
  predictor_ = nn::Mlp(layer_sizes(obs_dim, config), nn::Activation::relu);
  init_network(target_, rng.derive("target"));
  init_network(predictor_, rng.derive("predictor"));
  target_.set_threads(std::max(1, config.threads));
  predictor_.set_threads(std::max(1, config.threads));
  nn::AdamConfig adam;
  adam.lr = config.lr;
  optimizer_ = nn::Adam(predictor_.num_params(), adam);
  optimizer_.set_threads(config.threads);
}

void RndBonus::observe(std::span<const float> obs) {
  if (obs.size() != obs_dim_)
    throw std::invalid_argument("RndBonus::observe: expected " + std::to_string(obs_dim_) + " floats, got " +
                                std::to_string(obs.size()));
  obs_stats_.update(obs.data(), 1);
}

void RndBonus::observe(const float* obs, std::size_t rows) { obs_stats_.update(obs, rows); }

void RndBonus::normalize(const float* obs, std::size_t rows, float* out) const {
  const std::size_t n = rows * obs_dim_;
  std::copy(obs, obs + n, out);
  if (n) obs_stats_.normalize({out, n}, config_.obs_clip);
}

void RndBonus::run(const float* obs, std::size_t rows) {
  const std::size_t in = rows * obs_dim_;
  const std::size_t out = rows * static_cast<std::size_t>(config_.output);
  if (input_.size() < in) input_.resize(in);
  if (diff_.size() < out) diff_.resize(out);
  normalize(obs, rows, input_.data());

  // the two outputs live in separate networks, so both spans stay valid here
  const int n = static_cast<int>(rows);
  const std::span<const float> target = target_.forward(input_.data(), n);
  const std::span<const float> prediction = predictor_.forward(input_.data(), n);
  for (std::size_t i = 0; i < out; ++i) diff_[i] = prediction[i] - target[i];
}

void RndBonus::error(const float* obs, std::size_t rows, float* out) {
  if (rows == 0) return;
  run(obs, rows);
  const auto width = static_cast<std::size_t>(config_.output);
  for (std::size_t r = 0; r < rows; ++r) {
    const float* d = diff_.data() + r * width;
    float sum = 0.0f;
    for (std::size_t i = 0; i < width; ++i) sum += d[i] * d[i];
    out[r] = sum / static_cast<float>(width);
  }
}

float RndBonus::train(const float* obs, std::size_t rows) {
  if (rows == 0) return 0.0f;
  run(obs, rows);

  // loss = mean over rows and outputs of diff^2; dL/dprediction = 2 diff / (rows x width)
  const std::size_t out = rows * static_cast<std::size_t>(config_.output);
  const float grad_scale = 2.0f / static_cast<float>(out);
  double loss = 0.0;
  for (std::size_t i = 0; i < out; ++i) {
    loss += static_cast<double>(diff_[i]) * diff_[i];
    diff_[i] *= grad_scale;
  }
  predictor_.zero_grad();
  predictor_.backward(diff_.data());
  optimizer_.step(predictor_.params(), predictor_.grads());
  return static_cast<float>(loss / static_cast<double>(out));
}

void RndBonus::save(ArchiveWriter& out) const {
  target_.save(out, "target");
  predictor_.save(out, "predictor");
  optimizer_.save(out, "adam");
  obs_stats_.save(out, "obs_stats");
}

void RndBonus::load(const ArchiveReader& in) {
  target_.load(in, "target");
  predictor_.load(in, "predictor");
  optimizer_.load(in, "adam");
  obs_stats_.load(in, "obs_stats");
}

IntrinsicReturnScale::IntrinsicReturnScale(int actors, double gamma)
    : gamma_(gamma), returns_(static_cast<std::size_t>(std::max(actors, 0)), 0.0) {
  if (actors <= 0) throw std::invalid_argument("IntrinsicReturnScale: expected at least one actor");
  if (!(gamma >= 0.0 && gamma <= 1.0))
    throw std::invalid_argument("IntrinsicReturnScale: gamma must lie in [0, 1], got " + std::to_string(gamma));
}

void IntrinsicReturnScale::add(int actor, double reward, bool episode_end) {
  double& ret = returns_.at(static_cast<std::size_t>(actor));
  ret = gamma_ * ret + reward;
  const float value = static_cast<float>(ret);
  stats_.update(&value, 1);
  if (episode_end) ret = 0.0;
}

double IntrinsicReturnScale::scale() const {
  if (stats_.count() < 2) return 1.0;
  return stats_.stddev(0) + 1e-8;
}

void IntrinsicReturnScale::save(ArchiveWriter& out, std::string_view name) const {
  ArchiveWriter w = out.scope(name);
  w.put_doubles("returns", returns_);
  stats_.save(w, "stats");
}

void IntrinsicReturnScale::load(const ArchiveReader& in, std::string_view name) {
  const ArchiveReader r = in.scope(name);
  r.get_doubles("returns", returns_);
  stats_.load(r, "stats");
}

}  // namespace xplore::bonus
