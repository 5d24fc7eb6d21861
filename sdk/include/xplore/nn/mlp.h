// SPDX-License-Identifier: MIT
// A fully connected network over row-major float buffers, with backward for training.
#pragma once

#include <cstddef>
#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include "xplore/pimpl.h"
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
  Mlp();
  Mlp(std::vector<int> sizes, Activation hidden, Activation output = Activation::identity);
  // Copies are deep (parameters, gradients and scratch); a moved-from network may only be
  // assigned to or destroyed.
  XPLORE_PIMPL_MEMBERS(Mlp);

  // Weights uniform in +-1/sqrt(fan_in) and biases likewise (PyTorch's Linear default).
  void init(Rng& rng);

  int input_dim() const;
  int output_dim() const;
  const std::vector<int>& sizes() const;
  std::size_t num_params() const;
  std::span<float> params();
  std::span<const float> params() const;
  std::span<float> grads();
  std::span<const float> grads() const;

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
  int threads() const;

  // Inference for grouped inputs whose first `group_dim` features are shared by
  // `rows_per_group` consecutive rows (CEM: one state, many candidate actions). The
  // first layer's product with the shared part is done once per group. Input row r is
  // [group_x[r / rows_per_group], row_x[r]]; group_dim + row_dim == input_dim.
  // Does not keep state for backward and leaves forward's output and backward's state
  // alone; the result is valid until the next forward_grouped.
  std::span<const float> forward_grouped(const float* group_x, int groups, int group_dim,
                                         const float* row_x, int rows_per_group);

  // forward_grouped in parts that the caller runs on threads of its own (Cem's
  // maximize_critic: each thread samples, scores and ranks its own candidates, with no
  // hand-over between). begin_grouped_parts, from one thread before a call's parts, makes
  // scratch ready for `workers` threads and returns the parts' first rows with the call's
  // row count at the end: forward_grouped's chunks, or with one chunk its slices, which it
  // computes independently of each other. forward_grouped_part then computes part
  // [first, first + n) into out (n x output_dim) on the calling thread, with `worker`'s
  // scratch (0 <= worker < workers, one thread each at a time) and forward_grouped's
  // arguments: the values are forward_grouped's, bit for bit. A worker reads the weights
  // once, at its first part after begin_grouped_parts, for all its parts until the next
  // begin_grouped_parts or forward_grouped (so change the weights, begin again).
  std::span<const int> begin_grouped_parts(int workers, int groups, int group_dim, int rows_per_group);
  void forward_grouped_part(int worker, const float* group_x, int group_dim, const float* row_x, int rows_per_group,
                            int first, int n, float* out);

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
  // Everything else (layer offsets, activations, scratch buffers, the matrix products'
  // prepared weights) lives in mlp.cc: tuning the kernels changes no byte of this class,
  // so no plugin holding an Mlp needs rebuilding for it (sdk/README.md, the ABI rule).
  struct Impl;
  struct ChunkScratch;
  // floats between rows of layer l's values (and of their delta)
  std::ptrdiff_t values_ld(int l) const;
  // grads of layer l's weights += delta^T a (a: the layer's input, the last forward's rows)
  void add_weight_gradient(int l, const float* a);
  // forward_grouped's scratch sized for `workers` threads (rows > 0), each to prepare its
  // weights again; returns the chunk size
  std::ptrdiff_t size_grouped_scratch(int workers, int groups, int group_dim, int rows_per_group, int gemm_threads);
  // the call's weights made ready in s, once per call and thread
  void prepare_chunk_weights(ChunkScratch& s, int group_dim, bool packed);
  // one chunk of forward_grouped's rows into out (n x output_dim); `packed`: s.panels hold
  // this call's weights
  void forward_chunk(ChunkScratch& s, bool packed, const float* group_x, int group_dim, const float* row_x,
                     int rows_per_group, std::ptrdiff_t first, std::ptrdiff_t n, int gemm_threads, float* out);

  Pimpl<Impl> impl_;
};

// Applies an activation in place.
void apply_activation(Activation a, std::span<float> x);

}  // namespace xplore::nn
