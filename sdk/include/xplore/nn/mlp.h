// SPDX-License-Identifier: MIT
// A fully connected network over row-major float buffers, with backward for training.
#pragma once

#include <cstddef>
#include <span>
#include <string_view>
#include <vector>

#include "xplore/archive.h"
#include "xplore/rng.h"

namespace xplore::nn {

enum class Activation { identity, relu, tanh, sigmoid };

// Layers sizes[0] -> sizes[1] -> ... -> sizes.back(); `hidden` after every layer but the
// last, `output` after the last. All weights and biases live in one contiguous buffer
// (params()), and their gradients in another of the same layout (grads()), so optimisers,
// soft target updates and checkpoints treat a network as one span.
//
// Buffers for activations are kept inside the network and grow to the largest batch seen;
// once warm, forward and backward allocate nothing.
class Mlp {
 public:
  Mlp() = default;
  Mlp(std::vector<int> sizes, Activation hidden, Activation output = Activation::identity);

  // Weights uniform in +-1/sqrt(fan_in) and biases likewise (PyTorch's Linear default).
  void init(Rng& rng);

  int input_dim() const { return sizes_.front(); }
  int output_dim() const { return sizes_.back(); }
  const std::vector<int>& sizes() const { return sizes_; }
  std::size_t num_params() const { return params_.size(); }
  std::span<float> params() { return params_; }
  std::span<const float> params() const { return params_; }
  std::span<float> grads() { return grads_; }
  std::span<const float> grads() const { return grads_; }

  // Layer l's weight matrix (sizes[l+1] rows of sizes[l], row-major) and bias, as views
  // into params().
  std::span<float> weight(int layer);
  std::span<float> bias(int layer);

  // Forward for `rows` inputs (rows x input_dim); returns rows x output_dim, valid until
  // the next forward. Keeps what backward needs.
  std::span<const float> forward(const float* x, int rows);

  // Backward through the last forward: dy is rows x output_dim of dL/dy. Adds dL/dparams
  // into grads() (call zero_grad() first) and, if dx is given, writes dL/dx
  // (rows x input_dim).
  void backward(const float* dy, float* dx = nullptr);
  // Sets grads() to zero.
  void zero_grad();

  // Threads that share this network's matrix products (1: the calling thread alone, the
  // default). Results do not depend on it: each output value is computed by one thread in
  // one fixed order, whichever thread that is.
  void set_threads(int threads);
  int threads() const { return threads_; }

  // Inference for grouped inputs whose first `group_dim` features are shared by
  // `rows_per_group` consecutive rows (CEM: one state, many candidate actions). The
  // first layer's product with the shared part is done once per group. Input row r is
  // [group_x[r / rows_per_group], row_x[r]]; group_dim + row_dim == input_dim.
  // Does not keep state for backward and leaves forward's output and backward's state
  // alone; the result is valid until the next forward_grouped.
  std::span<const float> forward_grouped(const float* group_x, int groups, int group_dim,
                                         const float* row_x, int rows_per_group);

  // this = src (same shape).
  void copy_from(const Mlp& src);
  // this = (1 - tau) this + tau src (same shape).
  void soft_update_from(const Mlp& src, float tau);

  // Writes the layer sizes, activations and parameters under "name/".
  void save(ArchiveWriter& out, std::string_view name) const;
  // Reads parameters saved by save(); throws ArchiveError naming both shapes when the
  // stored network is not this one's shape. Clears grads() and the last forward.
  void load(const ArchiveReader& in, std::string_view name);

 private:
  std::vector<int> sizes_;
  Activation hidden_ = Activation::relu, output_ = Activation::identity;
  std::vector<float> params_, grads_;
  std::vector<std::size_t> w_offset_, b_offset_;
  int threads_ = 1;
  int rows_ = -1;                          // rows of the last forward; -1 before any
  std::vector<std::vector<float>> acts_;   // acts_[0] = input copy, acts_[l+1] = layer l out
  std::vector<float> delta_, delta_next_;  // backward scratch
  std::vector<float> dw_t_;                // backward: a narrow layer's dW^T
  // forward_grouped's scratch of one thread: a chunk's inputs and layer outputs, one
  // feature per row (features x chunk rows)
  struct ChunkScratch {
    std::vector<float> rows_t, a, b, dot;
    std::vector<float> slice;      // per thread, one slice's first-layer outputs
    std::vector<std::ptrdiff_t> slice_starts;
    std::vector<float> group_pre;  // the chunk's groups' shared first-layer part
    // this thread's copy of this call's weights, made ready for its products: W0's group
    // part (transposed, in gemm_ws) and, with several chunks, each layer's packed panels
    std::vector<float> gemm_ws;
    std::vector<std::vector<float>> panels;
    bool prepared = false;
  };
  // floats between rows of layer l's values in acts_[l] (and of their delta)
  std::ptrdiff_t values_ld(int l) const;
  // grads of layer l's weights += delta_^T a (a: the layer's input, rows_ rows)
  void add_weight_gradient(int l, const float* a);
  // one chunk of forward_grouped's rows; `packed`: s.panels hold this call's weights
  void forward_chunk(ChunkScratch& s, bool packed, const float* group_x, int group_dim, const float* row_x,
                     int rows_per_group, std::ptrdiff_t first, std::ptrdiff_t n, int gemm_threads);

  std::vector<ChunkScratch> chunk_scratch_;    // forward_grouped: one per thread
  std::vector<float> infer_out_;               // forward_grouped result
  std::vector<float> gemm_ws_;                 // transposed weights for the matrix products
};

// Applies an activation in place.
void apply_activation(Activation a, std::span<float> x);

}  // namespace xplore::nn
