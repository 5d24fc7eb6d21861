// SPDX-License-Identifier: MIT
// A 2-D convolution over channels-last float images, with backward for training.
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "xplore/archive.h"
#include "xplore/pimpl.h"
#include "xplore/nn/mlp.h"
#include "xplore/rng.h"

namespace xplore::nn {

// The sizes of a convolution: an input image of height x width x channels (channels last),
// `filters` filters of kernel x kernel x channels, moved by `stride` pixels, 'valid'
// padding (no pixel outside the image is read). MinAtar's DQN layer is
// {10, 10, C, 16, 3, 1}.
struct ConvShape {
  int height = 1;
  int width = 1;
  int channels = 1;
  int filters = 1;
  int kernel = 1;
  int stride = 1;

  int out_height() const { return (height - kernel) / stride + 1; }
  int out_width() const { return (width - kernel) / stride + 1; }
  // floats of one input image and of one output image
  int input_dim() const { return height * width * channels; }
  int output_dim() const { return out_height() * out_width() * filters; }
  // floats of one filter (kernel * kernel * channels)
  int patch_dim() const { return kernel * kernel * channels; }
  bool operator==(const ConvShape&) const = default;
};

// "10x10x4 -> 16 3x3/1", for messages.
std::string describe(const ConvShape& shape);

// A convolution layer with an activation after it. Input rows are images laid out
// height x width x channels (row-major, channels last); output rows are images of
// out_height x out_width x filters in the same layout, so a dense layer can read them as
// they are. Filter f's weights are kernel x kernel x channels (row-major), and all
// filters' weights then the biases live in one contiguous buffer (params()), their
// gradients in another of the same layout (grads()): optimisers, target updates and
// checkpoints treat the layer as one span, as they do an Mlp.
//
// forward lowers the batch to a patch matrix (im2col: one row of kernel*kernel*channels
// per output pixel) and runs one matrix product per batch through the same GEMM kernel as
// Mlp. Buffers are kept inside the layer and grow to the largest batch seen (or reserved
// with reserve()); once warm, forward and backward allocate nothing. Results do not depend
// on where the caller's buffers start.
class Conv2d {
 public:
  Conv2d();
  XPLORE_PIMPL_MEMBERS(Conv2d);
  // Throws std::invalid_argument unless every size is positive and the kernel fits in
  // the image.
  explicit Conv2d(const ConvShape& shape, Activation activation = Activation::identity);

  // Weights and biases uniform in +-1/sqrt(fan_in), fan_in = kernel * kernel * channels:
  // PyTorch's Conv2d default (Kaiming-uniform with a = sqrt(5)).
  void init(Rng& rng);

  // Allocates every buffer forward and backward need for up to `rows` images, so that
  // even the first pass at that size (or any smaller one) allocates nothing. forward()
  // calls it itself for a batch larger than any before.
  void reserve(int rows);

  const ConvShape& shape() const;
  Activation activation() const;
  int input_dim() const;
  int output_dim() const;
  std::size_t num_params() const;
  std::span<float> params();
  std::span<const float> params() const;
  std::span<float> grads();
  std::span<const float> grads() const;
  // The filters (filters rows of kernel*kernel*channels, row-major) and the biases
  // (filters), as views into params().
  std::span<float> weight();
  std::span<float> bias();

  // Forward for `rows` images (rows x input_dim); returns rows x output_dim, valid until
  // the next forward. Keeps what backward needs (not `x` itself).
  std::span<const float> forward(const float* x, int rows);

  // Backward through the last forward: dy is rows x output_dim of dL/dy (after the
  // activation). Adds dL/dparams into grads() (call zero_grad() first) and, if dx is
  // given, writes dL/dx (rows x input_dim).
  void backward(const float* dy, float* dx = nullptr);
  // Sets grads() to zero.
  void zero_grad();

  // Threads that share the layer's matrix products (1: the caller alone, the default);
  // results do not depend on it.
  void set_threads(int threads);
  int threads() const;

  // this = src (same shape).
  void copy_from(const Conv2d& src);
  // this = (1 - tau) this + tau src (same shape).
  void soft_update_from(const Conv2d& src, float tau);

  // Writes the shape, activation and parameters under "name/".
  void save(ArchiveWriter& out, std::string_view name) const;
  // Reads parameters saved by save(); throws ArchiveError naming both shapes when the
  // stored layer is not this one's shape. Clears grads() and the last forward.
  void load(const ArchiveReader& in, std::string_view name);

 private:
  struct Impl;  // parameters, the last forward's buffers and the products' workspace (src/nn/conv.cc)
  Pimpl<Impl> impl_;
};

}  // namespace xplore::nn
