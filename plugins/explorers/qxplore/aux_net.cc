// SPDX-License-Identifier: MIT
// AuxNet: forward, one MSE Adam step, soft target updates and checkpoints.
#include "aux_net.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace xplore::qxplore {

AuxNet::AuxNet(int input_dim, const AuxConfig& config, Rng init, bool with_target) : with_target_(with_target) {
  std::vector<int> sizes{input_dim};
  for (int l = 0; l < config.layers; ++l) sizes.push_back(config.hidden);
  sizes.push_back(1);
  net_ = nn::Mlp(sizes, nn::Activation::relu);
  net_.init(init);
  net_.set_threads(std::max(1, config.threads));
  if (with_target_) {
    target_ = nn::Mlp(sizes, nn::Activation::relu);
    target_.copy_from(net_);
    target_.set_threads(std::max(1, config.threads));
  }
  adam_ = nn::Adam(net_.num_params(), nn::AdamConfig{.lr = static_cast<float>(config.lr)});
  adam_.set_threads(config.threads);
}

std::span<const float> AuxNet::predict(const float* x, int rows) { return net_.forward(x, rows); }

std::span<const float> AuxNet::predict_target(const float* x, int rows) {
  if (!with_target_) throw std::logic_error("AuxNet::predict_target: this network has no target");
  return target_.forward(x, rows);
}

float AuxNet::fit(const float* x, const float* y, int rows) {
  if (rows <= 0) return 0.0f;
  dy_.resize(static_cast<std::size_t>(rows));  // grows once, then reused
  net_.zero_grad();
  const auto out = net_.forward(x, rows);
  const float scale = 2.0f / static_cast<float>(rows);
  double loss = 0;
  for (int r = 0; r < rows; ++r) {
    const float d = out[r] - y[r];
    loss += static_cast<double>(d) * d;
    dy_[r] = scale * d;
  }
  net_.backward(dy_.data());
  adam_.step(net_.params(), net_.grads());
  return static_cast<float>(loss / rows);
}

void AuxNet::soft_update(float tau) {
  if (with_target_) target_.soft_update_from(net_, tau);
}

void AuxNet::save(ArchiveWriter& out, std::string_view name) const {
  const std::string n(name);
  net_.save(out, n + "/net");
  if (with_target_) target_.save(out, n + "/target");
  adam_.save(out, n + "/adam");
}

void AuxNet::load(const ArchiveReader& in, std::string_view name) {
  const std::string n(name);
  net_.load(in, n + "/net");
  if (with_target_) target_.load(in, n + "/target");
  adam_.load(in, n + "/adam");
}

}  // namespace xplore::qxplore
