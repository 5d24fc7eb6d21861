// SPDX-License-Identifier: MIT
// The Q network: an optional convolution, trunk and heads as Mlp blocks, the dueling
// combine and its backward.
#include "q_network.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace xplore::ddqn {
namespace {

// grows a buffer to at least n values; never shrinks, so a warm buffer is never reallocated
void grow(std::vector<float>& v, std::size_t n) {
  if (v.size() < n) v.resize(n);
}

// in -> [hidden] -> out, with one hidden layer when hidden > 0
std::vector<int> head_sizes(int in, int hidden, int out) {
  if (hidden > 0) return {in, hidden, out};
  return {in, out};
}

}  // namespace

QNetwork::QNetwork(const QNetworkShape& shape) : shape_(shape) {
  if (shape_.obs_dim <= 0 || shape_.actions <= 0 || shape_.hidden <= 0 || shape_.layers <= 0 || shape_.head_hidden < 0)
    throw std::invalid_argument("QNetwork: expected positive obs_dim, actions, hidden and layers, got " +
                                std::to_string(shape_.obs_dim) + ", " + std::to_string(shape_.actions) + ", " +
                                std::to_string(shape_.hidden) + ", " + std::to_string(shape_.layers));
  int trunk_in = shape_.obs_dim;
  if (has_conv()) {
    const auto& image = shape_.image_shape;
    if (image.size() != 3 || image[0] * image[1] * image[2] != shape_.obs_dim)
      throw std::invalid_argument("QNetwork: an image shape is (height, width, channels) with height * width * "
                                  "channels == obs_dim " + std::to_string(shape_.obs_dim));
    // throws for a kernel that does not fit in the image
    conv_ = nn::Conv2d({.height = image[0],
                        .width = image[1],
                        .channels = image[2],
                        .filters = shape_.conv_filters,
                        .kernel = shape_.conv_kernel,
                        .stride = shape_.conv_stride},
                       nn::Activation::relu);
    trunk_in = conv_.output_dim();
  }
  // the trunk ends in a ReLU too: its output is the heads' hidden features
  std::vector<int> trunk{trunk_in};
  for (int l = 0; l < shape_.layers; ++l) trunk.push_back(shape_.hidden);
  blocks_.emplace_back(trunk, nn::Activation::relu, nn::Activation::relu);
  if (shape_.dueling) {
    blocks_.emplace_back(head_sizes(shape_.hidden, shape_.head_hidden, 1), nn::Activation::relu);
    blocks_.emplace_back(head_sizes(shape_.hidden, shape_.head_hidden, shape_.actions), nn::Activation::relu);
  } else {
    blocks_.emplace_back(head_sizes(shape_.hidden, shape_.head_hidden, shape_.actions), nn::Activation::relu);
  }
}

const char* QNetwork::block_name(int i) const {
  if (i == 0) return "trunk";
  if (!shape_.dueling) return "q";
  return i == 1 ? "value" : "advantage";
}

const char* QNetwork::group_name(int i) const {
  if (has_conv()) {
    if (i == 0) return "conv";
    --i;
  }
  return block_name(i);
}

std::span<float> QNetwork::group_params(int i) {
  if (has_conv() && i == 0) return conv_.params();
  return blocks_[static_cast<std::size_t>(i - (has_conv() ? 1 : 0))].params();
}

std::span<const float> QNetwork::group_params(int i) const {
  if (has_conv() && i == 0) return conv_.params();
  return blocks_[static_cast<std::size_t>(i - (has_conv() ? 1 : 0))].params();
}

std::span<float> QNetwork::group_grads(int i) {
  if (has_conv() && i == 0) return conv_.grads();
  return blocks_[static_cast<std::size_t>(i - (has_conv() ? 1 : 0))].grads();
}

void QNetwork::init(const Rng& rng) {
  if (has_conv()) {
    Rng r = rng.derive("conv");
    conv_.init(r);
  }
  for (int i = 0; i < num_blocks(); ++i) {
    Rng r = rng.derive(block_name(i));
    blocks_[static_cast<std::size_t>(i)].init(r);
  }
}

std::size_t QNetwork::num_params() const {
  std::size_t n = has_conv() ? conv_.num_params() : 0;
  for (const auto& b : blocks_) n += b.num_params();
  return n;
}

std::span<const float> QNetwork::forward(const float* obs, int rows) {
  rows_ = rows;
  const int n = shape_.actions;
  const float* trunk_in = obs;
  if (has_conv()) trunk_in = conv_.forward(obs, rows).data();
  const auto h = blocks_[0].forward(trunk_in, rows);
  if (!shape_.dueling) return blocks_[1].forward(h.data(), rows);

  // Q = V + A - mean_a A, row by row
  const auto value = blocks_[1].forward(h.data(), rows);
  const auto advantage = blocks_[2].forward(h.data(), rows);
  grow(q_, static_cast<std::size_t>(rows) * n);
  const float inv_n = 1.0f / static_cast<float>(n);
  for (int r = 0; r < rows; ++r) {
    const float* a = advantage.data() + static_cast<std::size_t>(r) * n;
    float sum = 0.0f;
    for (int k = 0; k < n; ++k) sum += a[k];
    const float base = value[r] - sum * inv_n;
    float* q = q_.data() + static_cast<std::size_t>(r) * n;
    for (int k = 0; k < n; ++k) q[k] = base + a[k];
  }
  return {q_.data(), static_cast<std::size_t>(rows) * n};
}

void QNetwork::backward(const float* dq) {
  const int rows = rows_;
  if (rows == 0) return;
  const int n = shape_.actions;
  const std::size_t trunk_values = static_cast<std::size_t>(rows) * shape_.hidden;
  grow(dtrunk_, trunk_values);
  float* dfeatures = nullptr;
  if (has_conv()) {
    grow(dfeatures_, static_cast<std::size_t>(rows) * conv_.output_dim());
    dfeatures = dfeatures_.data();
  }
  if (!shape_.dueling) {
    blocks_[1].backward(dq, dtrunk_.data());
    blocks_[0].backward(dtrunk_.data(), dfeatures);
    if (dfeatures) conv_.backward(dfeatures);
    return;
  }

  // dV = sum_a dQ; dA_k = dQ_k - mean_a dQ (the mean's share flows back to every A)
  grow(dvalue_, static_cast<std::size_t>(rows));
  grow(dadvantage_, static_cast<std::size_t>(rows) * n);
  grow(dtrunk_head_, trunk_values);
  const float inv_n = 1.0f / static_cast<float>(n);
  for (int r = 0; r < rows; ++r) {
    const float* g = dq + static_cast<std::size_t>(r) * n;
    float sum = 0.0f;
    for (int k = 0; k < n; ++k) sum += g[k];
    dvalue_[r] = sum;
    const float mean = sum * inv_n;
    float* da = dadvantage_.data() + static_cast<std::size_t>(r) * n;
    for (int k = 0; k < n; ++k) da[k] = g[k] - mean;
  }

  // both streams send their gradient into the shared trunk
  blocks_[1].backward(dvalue_.data(), dtrunk_.data());
  blocks_[2].backward(dadvantage_.data(), dtrunk_head_.data());
  for (std::size_t i = 0; i < trunk_values; ++i) dtrunk_[i] += dtrunk_head_[i];
  blocks_[0].backward(dtrunk_.data(), dfeatures);
  if (dfeatures) conv_.backward(dfeatures);
}

void QNetwork::zero_grad() {
  if (has_conv()) conv_.zero_grad();
  for (auto& b : blocks_) b.zero_grad();
}

void QNetwork::set_threads(int threads) {
  if (has_conv()) conv_.set_threads(threads);
  for (auto& b : blocks_) b.set_threads(threads);
}

void QNetwork::copy_from(const QNetwork& src) {
  if (src.blocks_.size() != blocks_.size())
    throw std::invalid_argument("QNetwork::copy_from: the networks have different heads");
  if (src.has_conv() != has_conv())
    throw std::invalid_argument("QNetwork::copy_from: one network has a convolution, the other not");
  if (has_conv()) conv_.copy_from(src.conv_);
  for (std::size_t i = 0; i < blocks_.size(); ++i) blocks_[i].copy_from(src.blocks_[i]);
}

void QNetwork::save(ArchiveWriter& out, std::string_view name) const {
  if (has_conv()) conv_.save(out, std::string(name) + "/conv");
  for (int i = 0; i < num_blocks(); ++i)
    blocks_[static_cast<std::size_t>(i)].save(out, std::string(name) + "/" + block_name(i));
}

void QNetwork::load(const ArchiveReader& in, std::string_view name) {
  if (has_conv()) conv_.load(in, std::string(name) + "/conv");
  for (int i = 0; i < num_blocks(); ++i)
    blocks_[static_cast<std::size_t>(i)].load(in, std::string(name) + "/" + block_name(i));
  rows_ = 0;
}

}  // namespace xplore::ddqn
