// A Q network over dense layers: a shared MLP trunk, then either a dueling head
// (value and advantage streams, Q = V + A - mean A) or a plain head straight to Q.
#pragma once

#include <cstddef>
#include <span>
#include <string_view>
#include <vector>

#include "xplore/archive.h"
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
};

// Q(s, .) for a batch of observations, built from nn::Mlp blocks: block 0 is the trunk;
// with dueling, block 1 is the value stream (-> 1) and block 2 the advantage stream
// (-> actions); without, block 1 is the Q head (-> actions). Each block owns its flat
// parameters and gradients, so optimisers and checkpoints work block by block.
//
// Scratch buffers grow to the largest batch seen; once warm, forward and backward
// allocate nothing.
class QNetwork {
 public:
  QNetwork() = default;
  // Builds the blocks with zero parameters; call init() or copy_from() next.
  explicit QNetwork(const QNetworkShape& shape);

  // Initialises every block from its own stream under `rng` ("trunk", "value", "advantage"
  // or "q"), PyTorch's Linear default in each layer; `rng` itself is not advanced.
  void init(const Rng& rng);

  const QNetworkShape& shape() const { return shape_; }
  int actions() const { return shape_.actions; }
  // Number of Mlp blocks (3 dueling, 2 plain).
  int num_blocks() const { return static_cast<int>(blocks_.size()); }
  nn::Mlp& block(int i) { return blocks_[static_cast<std::size_t>(i)]; }
  const nn::Mlp& block(int i) const { return blocks_[static_cast<std::size_t>(i)]; }
  // Block i's name: "trunk", then "value" and "advantage" (dueling) or "q" (plain).
  const char* block_name(int i) const;
  // Total parameter count over all blocks.
  std::size_t num_params() const;

  // Q values for `rows` observations (rows x obs_dim); returns rows x actions, valid until
  // the next forward. Keeps what backward needs.
  std::span<const float> forward(const float* obs, int rows);

  // Backward through the last forward: dq is rows x actions of dL/dQ. Adds into every
  // block's grads() (call zero_grad() first).
  void backward(const float* dq);
  // Sets every block's gradients to zero.
  void zero_grad();

  // this = src (same shape).
  void copy_from(const QNetwork& src);

  // Writes every block under "name/<block>/".
  void save(ArchiveWriter& out, std::string_view name) const;
  // Reads blocks saved by save(); throws ArchiveError when the stored shape differs.
  void load(const ArchiveReader& in, std::string_view name);

 private:
  QNetworkShape shape_;
  std::vector<nn::Mlp> blocks_;
  int rows_ = 0;                   // rows of the last forward
  std::vector<float> q_;           // rows x actions, the combined Q of the last forward
  std::vector<float> dvalue_;      // rows, dL/dV
  std::vector<float> dadvantage_;  // rows x actions, dL/dA
  std::vector<float> dtrunk_;      // rows x trunk width, dL/dh summed over the heads
  std::vector<float> dtrunk_head_; // rows x trunk width, one head's share
};

}  // namespace xplore::ddqn
