// SPDX-License-Identifier: MIT
// A Q network: for image observations a convolution first, then a shared MLP trunk, then
// either a dueling head (value and advantage streams, Q = V + A - mean A) or a plain head
// straight to Q.
#pragma once

#include <cstddef>
#include <span>
#include <string_view>
#include <vector>

#include "xplore/archive.h"
#include "xplore/nn/conv.h"
#include "xplore/nn/mlp.h"
#include "xplore/rng.h"

namespace xplore::ddqn {

// The sizes of a Q network.
struct QNetworkShape {
  int obs_dim = 1;
  int actions = 2;
  int hidden = 512;      // units in each trunk layer
  int layers = 1;        // trunk layers (ReLU after each, the last included)
  int head_hidden = 0;   // units of one ReLU layer inside each head; 0: linear heads
  bool dueling = true;
  // Image observations: (height, width, channels), channels last, with height * width *
  // channels == obs_dim; then a ReLU convolution of conv_filters conv_kernel x conv_kernel
  // filters, stride conv_stride, 'valid' padding, comes before the trunk. Empty: no conv.
  std::vector<int> image_shape;
  int conv_filters = 16;
  int conv_kernel = 3;
  int conv_stride = 1;
};

// Q(s, .) for a batch of observations, built from nn::Mlp blocks: block 0 is the trunk;
// with dueling, block 1 is the value stream (-> 1) and block 2 the advantage stream
// (-> actions); without, block 1 is the Q head (-> actions). With an image shape an
// nn::Conv2d (ReLU) reads the observation and the trunk reads its feature maps. Each
// block and the convolution own their flat parameters and gradients: the parameter
// groups (the convolution, if any, then every block) are what optimisers and checkpoints
// work through, one by one.
//
// Scratch buffers grow to the largest batch seen; once warm, forward and backward
// allocate nothing.
class QNetwork {
 public:
  QNetwork() = default;
  // Builds the blocks with zero parameters; call init() or copy_from() next.
  explicit QNetwork(const QNetworkShape& shape);

  // Initialises every group from its own stream under `rng` ("conv", "trunk", "value",
  // "advantage" or "q"), PyTorch's Linear and Conv2d defaults; `rng` is not advanced.
  void init(const Rng& rng);

  const QNetworkShape& shape() const { return shape_; }
  int actions() const { return shape_.actions; }
  // Number of Mlp blocks (3 dueling, 2 plain).
  int num_blocks() const { return static_cast<int>(blocks_.size()); }
  nn::Mlp& block(int i) { return blocks_[static_cast<std::size_t>(i)]; }
  const nn::Mlp& block(int i) const { return blocks_[static_cast<std::size_t>(i)]; }
  // Block i's name: "trunk", then "value" and "advantage" (dueling) or "q" (plain).
  const char* block_name(int i) const;
  // The convolution in front of the trunk (image observations only).
  bool has_conv() const { return !shape_.image_shape.empty(); }
  nn::Conv2d& conv() { return conv_; }
  const nn::Conv2d& conv() const { return conv_; }

  // Parameter groups: the convolution first (if any), then every block in order.
  int num_groups() const { return num_blocks() + (has_conv() ? 1 : 0); }
  // Group i's name: "conv", or the name of the block it is.
  const char* group_name(int i) const;
  std::span<float> group_params(int i);
  std::span<const float> group_params(int i) const;
  std::span<float> group_grads(int i);

  // Total parameter count over all groups.
  std::size_t num_params() const;

  // Q values for `rows` observations (rows x obs_dim); returns rows x actions, valid until
  // the next forward. Keeps what backward needs.
  std::span<const float> forward(const float* obs, int rows);

  // Backward through the last forward: dq is rows x actions of dL/dQ. Adds into every
  // group's gradients (call zero_grad() first).
  void backward(const float* dq);
  // Sets every group's gradients to zero.
  void zero_grad();

  // this = src (same shape).
  void copy_from(const QNetwork& src);
  // Threads for every block's (and the convolution's) matrix products.
  void set_threads(int threads);

  // Writes every group under "name/<group>/".
  void save(ArchiveWriter& out, std::string_view name) const;
  // Reads blocks saved by save(); throws ArchiveError when the stored shape differs.
  void load(const ArchiveReader& in, std::string_view name);

 private:
  QNetworkShape shape_;
  nn::Conv2d conv_;                // image observations only
  std::vector<nn::Mlp> blocks_;
  int rows_ = 0;                   // rows of the last forward
  std::vector<float> q_;           // rows x actions, the combined Q of the last forward
  std::vector<float> dvalue_;      // rows, dL/dV
  std::vector<float> dadvantage_;  // rows x actions, dL/dA
  std::vector<float> dtrunk_;      // rows x trunk width, dL/dh summed over the heads
  std::vector<float> dtrunk_head_; // rows x trunk width, one head's share
  std::vector<float> dfeatures_;   // rows x conv output, dL/d(conv output)
};

}  // namespace xplore::ddqn
