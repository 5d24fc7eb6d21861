// SPDX-License-Identifier: MIT
// Fully connected network: forward, backward and grouped inference over row-major floats,
// with Eigen maps over SDK-owned buffers (Eigen never appears in a header).
#include "xplore/nn/mlp.h"

#include "gemm.h"
#include "parallel.h"

#include "blocks.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

namespace xplore::nn {
namespace {

using Index = Eigen::Index;

// rows per pass of forward_grouped through the whole network: 256 rows of 256 floats keep
// both chunk buffers in L2 (512 measured within noise of it, 1024 much slower)
constexpr Index kGroupedChunk = 256;
// Buffers of layer values are kept in rows this much longer than the values when their
// width is a multiple of 64 floats (a hidden layer's values and deltas; forward_grouped's
// feature rows of a chunk): at such a stride a product's 32-column panel of B falls in a
// few L1 sets and misses (1-3% on 256-wide layers)
constexpr Index kLdPad = 16;
Index padded_ld(Index width) { return width % 64 == 0 ? width + kLdPad : width; }
// the matrix products' panels of c are 32 columns wide; inputs narrower than that take the
// transposed weight-gradient product
constexpr Index kPanelColumns = 32;
constexpr Index kNarrowInput = kPanelColumns;
// forward_grouped takes its first two layers a panel of candidates at a time: the slice's
// first-layer outputs (32 KiB for 256 features) stay in L1 between the two products
constexpr Index kSliceColumns = kPanelColumns;

using detail::gemm_add;
using detail::grow;

// Element-wise work follows one rule: every element of a buffer takes the same code path,
// whatever the buffer's address. Plain loops give that (the compiler vectorises them with
// the scalar semantics). Eigen's element-wise loops over an unaligned buffer peel a head
// and tail into scalar code, and for some functions (sqrt, log, cos in Eigen 3.4) the
// scalar version rounds differently from the packet one, so results would change with
// where malloc put a buffer and a resumed run could drift. Eigen's transcendental
// functions therefore run on aligned fixed-size blocks only.
using detail::Block;
using detail::kBlock;

// x[0, n) = f(x) in blocks; f(in, out) writes out from in, both aligned blocks
template <typename F>
void blockwise(float* x, std::size_t n, F f) {
  Block in, out;
  for (std::size_t i = 0; i < n; i += kBlock) {
    const std::size_t len = std::min<std::size_t>(kBlock, n - i);
    std::memcpy(in.data(), x + i, len * sizeof(float));
    std::fill(in.data() + len, in.data() + kBlock, 0.0f);
    f(in, out);
    std::memcpy(x + i, out.data(), len * sizeof(float));
  }
}

// out (rows x width, rows ld apart) = `row` repeated, ready for a product to be added
void fill_rows(float* out, Index rows, const float* row, Index width, Index ld) {
  for (Index r = 0; r < rows; ++r) std::memcpy(out + r * ld, row, width * sizeof(float));
}

// delta *= f'(pre) for y = f(pre), written in terms of the layer output y
void multiply_derivative(Activation act, float* delta, const float* y, std::size_t n) {
  switch (act) {
    case Activation::identity:
      break;
    case Activation::relu:
      for (std::size_t i = 0; i < n; ++i) delta[i] = y[i] > 0.0f ? delta[i] : 0.0f;
      break;
    case Activation::tanh:
      for (std::size_t i = 0; i < n; ++i) delta[i] *= 1.0f - y[i] * y[i];
      break;
    case Activation::sigmoid:
      for (std::size_t i = 0; i < n; ++i) delta[i] *= y[i] * (1.0f - y[i]);
      break;
  }
}

// the same on rows of `width` values, ld apart
void multiply_derivative_rows(Activation act, float* delta, const float* y, Index rows, Index width, Index ld) {
  for (Index r = 0; r < rows; ++r)
    multiply_derivative(act, delta + r * ld, y + r * ld, static_cast<std::size_t>(width));
}

std::string shape_text(const std::vector<std::uint64_t>& sizes) {
  std::string text;
  for (std::size_t i = 0; i < sizes.size(); ++i) {
    if (i) text += '-';
    text += std::to_string(sizes[i]);
  }
  return text;
}

std::vector<std::uint64_t> sizes_u64(const std::vector<int>& sizes) {
  return std::vector<std::uint64_t>(sizes.begin(), sizes.end());
}

}  // namespace

void apply_activation(Activation a, std::span<float> x) {
  float* v = x.data();
  const std::size_t n = x.size();
  switch (a) {
    case Activation::identity:
      break;
    case Activation::relu:
      for (std::size_t i = 0; i < n; ++i) v[i] = v[i] > 0.0f ? v[i] : 0.0f;
      break;
    case Activation::tanh:
      blockwise(v, n, [](const Block& in, Block& out) { out = in.tanh(); });
      break;
    case Activation::sigmoid:
      blockwise(v, n, [](const Block& in, Block& out) { out = in.logistic(); });
      break;
  }
}

namespace {

// apply_activation on rows of `width` values, ld apart
void activate_rows(Activation act, float* y, Index rows, Index width, Index ld) {
  if (ld == width) return apply_activation(act, {y, static_cast<std::size_t>(rows * width)});
  for (Index r = 0; r < rows; ++r) apply_activation(act, {y + r * ld, static_cast<std::size_t>(width)});
}

}  // namespace

struct Mlp::ChunkScratch {
  // forward_grouped's scratch of one thread: a chunk's inputs and layer outputs, one
  // feature per row (features x chunk rows)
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

// What the public header leaves out: the layout, the buffers and the scratch.
struct Mlp::Impl {
  std::vector<int> sizes_;
  Activation hidden_ = Activation::relu, output_ = Activation::identity;
  std::vector<float> params_, grads_;
  std::vector<std::size_t> w_offset_, b_offset_;
  int threads_ = 1;
  int rows_ = -1;                          // rows of the last forward; -1 before any
  std::vector<std::vector<float>> acts_;   // acts_[0] = input copy, acts_[l+1] = layer l out
  std::vector<float> delta_, delta_next_;  // backward scratch
  std::vector<float> dw_t_;                // backward: a narrow layer's dW^T
  std::vector<ChunkScratch> chunk_scratch_;  // forward_grouped: one per thread
  std::vector<float> infer_out_;             // forward_grouped result
  // begin_grouped_parts: the parts' first rows (the row count at the end), whether the
  // call packs its weights, and the workers made ready (0: none, or forward_grouped since)
  std::vector<int> part_starts_;
  bool parts_packed_ = false;
  int parts_workers_ = 0;
  std::vector<float> gemm_ws_;               // transposed weights for the matrix products
};

Mlp::Mlp() = default;
XPLORE_PIMPL_MEMBERS_DEFAULT(Mlp);

int Mlp::input_dim() const { return impl_->sizes_.front(); }
int Mlp::output_dim() const { return impl_->sizes_.back(); }
const std::vector<int>& Mlp::sizes() const { return impl_->sizes_; }
std::size_t Mlp::num_params() const { return impl_->params_.size(); }
std::span<float> Mlp::params() { return impl_->params_; }
std::span<const float> Mlp::params() const { return impl_->params_; }
std::span<float> Mlp::grads() { return impl_->grads_; }
std::span<const float> Mlp::grads() const { return impl_->grads_; }
int Mlp::threads() const { return impl_->threads_; }

Mlp::Mlp(std::vector<int> sizes, Activation hidden, Activation output) : impl_() {
  impl_->sizes_ = std::move(sizes);
  impl_->hidden_ = hidden;
  impl_->output_ = output;
  if (impl_->sizes_.size() < 2)
    throw std::invalid_argument("Mlp: expected at least an input and an output size, got " +
                                std::to_string(impl_->sizes_.size()) + " sizes");
  for (int s : impl_->sizes_)
    if (s <= 0)
      throw std::invalid_argument("Mlp: layer sizes must be positive, got " +
                                  shape_text(sizes_u64(impl_->sizes_)));

  // lay out W0, b0, W1, b1, ... in one buffer
  const std::size_t layers = impl_->sizes_.size() - 1;
  impl_->w_offset_.resize(layers);
  impl_->b_offset_.resize(layers);
  std::size_t offset = 0;
  for (std::size_t l = 0; l < layers; ++l) {
    const auto in = static_cast<std::size_t>(impl_->sizes_[l]);
    const auto out = static_cast<std::size_t>(impl_->sizes_[l + 1]);
    impl_->w_offset_[l] = offset;
    offset += out * in;
    impl_->b_offset_[l] = offset;
    offset += out;
  }
  impl_->params_.assign(offset, 0.0f);
  impl_->grads_.assign(offset, 0.0f);
  impl_->acts_.resize(layers + 1);
}

void Mlp::init(Rng& rng) {
  for (std::size_t l = 0; l + 1 < impl_->sizes_.size(); ++l) {
    const float bound = 1.0f / std::sqrt(static_cast<float>(impl_->sizes_[l]));
    for (float& w : weight(static_cast<int>(l))) w = rng.uniform(-bound, bound);
    for (float& b : bias(static_cast<int>(l))) b = rng.uniform(-bound, bound);
  }
}

std::span<float> Mlp::weight(int layer) {
  if (layer < 0 || layer + 1 >= static_cast<int>(impl_->sizes_.size()))
    throw std::out_of_range("Mlp::weight: no layer " + std::to_string(layer));
  const auto n = static_cast<std::size_t>(impl_->sizes_[layer]) * impl_->sizes_[layer + 1];
  return {impl_->params_.data() + impl_->w_offset_[layer], n};
}

std::span<float> Mlp::bias(int layer) {
  if (layer < 0 || layer + 1 >= static_cast<int>(impl_->sizes_.size()))
    throw std::out_of_range("Mlp::bias: no layer " + std::to_string(layer));
  return {impl_->params_.data() + impl_->b_offset_[layer], static_cast<std::size_t>(impl_->sizes_[layer + 1])};
}

Index Mlp::values_ld(int l) const {
  // hidden layers only: the input copy and the output stay as the caller's rows
  const int layers = static_cast<int>(impl_->sizes_.size()) - 1;
  const Index width = impl_->sizes_[static_cast<std::size_t>(l)];
  return l == 0 || l == layers ? width : padded_ld(width);
}

std::span<const float> Mlp::forward(const float* x, int rows) {
  if (impl_->sizes_.empty()) throw std::logic_error("Mlp::forward: the network has no layers");
  if (rows < 0) throw std::invalid_argument("Mlp::forward: negative row count");
  const int layers = static_cast<int>(impl_->sizes_.size()) - 1;
  impl_->rows_ = rows;

  // keep a copy of the input: the first layer's weight gradient needs it
  const std::size_t in_values = static_cast<std::size_t>(rows) * impl_->sizes_[0];
  grow(impl_->acts_[0], in_values);
  if (in_values) std::memcpy(impl_->acts_[0].data(), x, in_values * sizeof(float));

  for (int l = 0; l < layers; ++l) {
    const Index in = impl_->sizes_[l], out = impl_->sizes_[l + 1];
    const Index lda = values_ld(l), ldy = values_ld(l + 1);
    grow(impl_->acts_[l + 1], static_cast<std::size_t>(rows) * ldy);
    float* y = impl_->acts_[l + 1].data();
    const float* w = impl_->params_.data() + impl_->w_offset_[l];
    const float* b = impl_->params_.data() + impl_->b_offset_[l];
    const Activation act = l + 1 == layers ? impl_->output_ : impl_->hidden_;
    if (detail::is_gemv(rows, out, false, true, lda, in, ldy)) {
      fill_rows(y, rows, b, out, ldy);
      gemm_add(rows, out, in, impl_->acts_[l].data(), lda, false, w, in, true, y, ldy, impl_->gemm_ws_);
      activate_rows(act, y, rows, out, ldy);
      continue;
    }
    // y = x W^T + b, the ReLU fused into the product's stores
    const auto wt = detail::prepare_b(in, out, w, in, true, impl_->gemm_ws_, impl_->threads_);
    const detail::Epilogue e{.accumulate = false, .col_bias = b, .relu = act == Activation::relu};
    detail::gemm(rows, impl_->acts_[l].data(), lda, false, wt, y, ldy, e, impl_->threads_);
    if (act != Activation::relu) activate_rows(act, y, rows, out, ldy);
  }
  return {impl_->acts_[layers].data(), static_cast<std::size_t>(rows) * impl_->sizes_.back()};
}

void Mlp::backward(const float* dy, float* dx) {
  if (impl_->rows_ < 0) throw std::logic_error("Mlp::backward: no forward pass to go back through");
  const int layers = static_cast<int>(impl_->sizes_.size()) - 1;
  const Index rows = impl_->rows_;
  if (rows == 0) return;

  Index widest = 0;
  for (int l = 1; l <= layers; ++l) widest = std::max(widest, values_ld(l));
  grow(impl_->delta_, static_cast<std::size_t>(rows * widest));
  grow(impl_->delta_next_, static_cast<std::size_t>(rows * widest));

  // delta = dL/d(pre-activation) of the last layer
  const std::size_t out_values = static_cast<std::size_t>(rows) * impl_->sizes_.back();
  std::memcpy(impl_->delta_.data(), dy, out_values * sizeof(float));
  multiply_derivative(impl_->output_, impl_->delta_.data(), impl_->acts_[layers].data(), out_values);

  for (int l = layers - 1; l >= 0; --l) {
    const Index in = impl_->sizes_[l], out = impl_->sizes_[l + 1];
    const Index lda = values_ld(l), ldd = values_ld(l + 1);  // layer l's input; its delta
    const float* a = impl_->acts_[l].data();
    const float* w = impl_->params_.data() + impl_->w_offset_[l];

    // dW += delta^T a; db += column sums of delta
    add_weight_gradient(l, a);
    float* db = impl_->grads_.data() + impl_->b_offset_[l];
    for (Index r = 0; r < rows; ++r) {
      const float* d = impl_->delta_.data() + r * ldd;
      for (Index o = 0; o < out; ++o) db[o] += d[o];
    }

    // delta of the layer below = (delta W) * f'(its output), rows lda apart like its output
    if (l > 0) {
      if (detail::is_gemv(rows, in, false, false, ldd, in, lda)) {
        for (Index r = 0; r < rows; ++r) std::fill_n(impl_->delta_next_.data() + r * lda, in, 0.0f);
        gemm_add(rows, in, out, impl_->delta_.data(), ldd, false, w, in, false, impl_->delta_next_.data(), lda, impl_->gemm_ws_);
        multiply_derivative_rows(impl_->hidden_, impl_->delta_next_.data(), a, rows, in, lda);
      } else {
        // ReLU's derivative is fused into the product's stores; the others follow it
        const bool relu = impl_->hidden_ == Activation::relu;
        const detail::Epilogue e{.accumulate = false, .keep_positive = relu ? a : nullptr};
        detail::gemm(rows, impl_->delta_.data(), ldd, false, detail::prepare_b(out, in, w, in, false, impl_->gemm_ws_),
                     impl_->delta_next_.data(), lda, e, impl_->threads_);
        if (!relu) multiply_derivative_rows(impl_->hidden_, impl_->delta_next_.data(), a, rows, in, lda);
      }
      std::swap(impl_->delta_, impl_->delta_next_);
    } else if (dx) {
      std::fill_n(dx, static_cast<std::size_t>(rows) * in, 0.0f);
      gemm_add(rows, in, out, impl_->delta_.data(), ldd, false, w, in, false, dx, in, impl_->gemm_ws_, impl_->threads_);
    }
  }
}

void Mlp::add_weight_gradient(int l, const float* a) {
  const Index rows = impl_->rows_, in = impl_->sizes_[l], out = impl_->sizes_[l + 1];
  const Index lda = values_ld(l), ldd = values_ld(l + 1);
  float* dw = impl_->grads_.data() + impl_->w_offset_[l];
  if (in >= kNarrowInput || out <= in) {
    gemm_add(out, in, rows, impl_->delta_.data(), ldd, true, a, lda, false, dw, in, impl_->gemm_ws_, impl_->threads_);
    return;
  }
  // a narrow input (the first layer's 23 of a critic) would fill a fraction of every
  // 32-column panel of dW: dW^T = a^T delta fills whole panels with the same chains of
  // products, added to dW after them rather than before (the same bits on zeroed grads)
  grow(impl_->dw_t_, static_cast<std::size_t>(in) * out);
  const detail::Epilogue e{.accumulate = false};
  detail::gemm(in, a, lda, true, detail::prepare_b(rows, out, impl_->delta_.data(), ldd, false, impl_->gemm_ws_), impl_->dw_t_.data(), out,
               e, impl_->threads_);
  for (Index o = 0; o < out; ++o)
    for (Index i = 0; i < in; ++i) dw[o * in + i] += impl_->dw_t_[i * out + o];
}

void Mlp::zero_grad() { std::fill(impl_->grads_.begin(), impl_->grads_.end(), 0.0f); }

void Mlp::set_threads(int threads) {
  if (threads < 1) throw std::invalid_argument("Mlp::set_threads: expected at least 1 thread, got " + std::to_string(threads));
  impl_->threads_ = threads;
}

namespace {

// forward_grouped's checks of its arguments, for `caller`'s message
void check_grouped(const std::vector<int>& sizes, const char* caller, int groups, int group_dim, int rows_per_group) {
  if (sizes.empty()) throw std::logic_error(std::string(caller) + ": the network has no layers");
  const int in = sizes[0];
  if (groups < 0 || rows_per_group < 0 || group_dim < 0 || group_dim > in)
    throw std::invalid_argument(std::string(caller) + ": expected 0 <= group_dim <= " + std::to_string(in) +
                                " and non-negative counts, got group_dim " + std::to_string(group_dim));
}

// forward_chunk's slices of its rows [first, first + n), as offsets from first with n at
// the end: at most a panel of candidates each, and where a group is as wide as a panel
// and has a row part, never two groups' candidates
template <typename T>
void slice_starts(Index first, Index n, Index rows_per_group, Index row_dim, std::vector<T>& starts) {
  const bool per_group = rows_per_group >= kPanelColumns && row_dim > 0;
  starts.clear();
  for (Index c0 = 0; c0 < n;) {
    starts.push_back(c0);
    const Index group_end = (first + c0) / rows_per_group * rows_per_group + rows_per_group - first;
    c0 = std::min({n, c0 + kSliceColumns, per_group ? group_end : n});
  }
  starts.push_back(n);
}

}  // namespace

Index Mlp::size_grouped_scratch(int workers, int groups, int group_dim, int rows_per_group, int gemm_threads) {
  const int layers = static_cast<int>(impl_->sizes_.size()) - 1;
  const int row_dim = impl_->sizes_[0] - group_dim;
  const Index rows = static_cast<Index>(groups) * rows_per_group;
  const Index chunk = std::min<Index>(rows, kGroupedChunk);  // rows > 0
  const bool packed = rows > chunk;
  if (impl_->chunk_scratch_.size() < static_cast<std::size_t>(workers)) impl_->chunk_scratch_.resize(static_cast<std::size_t>(workers));
  // Every thread's scratch grows to this call's largest chunk before any runs: which thread
  // takes which chunk changes from call to call, and a warm call must not allocate
  const Index h = impl_->sizes_[1], widest = *std::max_element(impl_->sizes_.begin() + 1, impl_->sizes_.end());
  const Index ld_max = chunk + kLdPad;  // padded_ld(n) <= n + kLdPad for every n <= chunk
  const Index groups_max = std::min<Index>(groups, (chunk + rows_per_group - 2) / rows_per_group + 1);
  for (int w = 0; w < workers; ++w) {
    ChunkScratch& s = impl_->chunk_scratch_[static_cast<std::size_t>(w)];
    s.prepared = false;
    grow(s.rows_t, static_cast<std::size_t>(row_dim * ld_max));
    grow(s.a, static_cast<std::size_t>(widest * ld_max));
    grow(s.b, static_cast<std::size_t>(widest * ld_max));
    grow(s.dot, static_cast<std::size_t>(ld_max));
    grow(s.group_pre, static_cast<std::size_t>(groups_max * h));
    if (layers >= 2) grow(s.slice, static_cast<std::size_t>(h * kSliceColumns * gemm_threads));
    s.slice_starts.reserve(static_cast<std::size_t>(chunk + 2));
    grow(s.gemm_ws, detail::prepared_b_floats(group_dim, h, true));
    s.panels.resize(static_cast<std::size_t>(layers));
    for (int l = 0; l < layers && packed; ++l)
      grow(s.panels[static_cast<std::size_t>(l)], detail::prepared_a_floats(impl_->sizes_[l + 1], l == 0 ? row_dim : impl_->sizes_[l]));
  }
  return chunk;
}

void Mlp::prepare_chunk_weights(ChunkScratch& s, int group_dim, bool packed) {
  if (s.prepared) return;
  // W0's group part transposed for the groups' shared part, and the packed panels
  const int layers = static_cast<int>(impl_->sizes_.size()) - 1;
  const Index in = impl_->sizes_[0], row_dim = in - group_dim;
  detail::prepare_b(group_dim, impl_->sizes_[1], impl_->params_.data() + impl_->w_offset_[0], in, true, s.gemm_ws);
  for (int l = 0; l < layers && packed; ++l) {
    const Index lin = l == 0 ? row_dim : impl_->sizes_[l];
    const float* w = impl_->params_.data() + impl_->w_offset_[l] + (l == 0 ? group_dim : 0);
    detail::prepare_a(impl_->sizes_[l + 1], lin, w, impl_->sizes_[l], false, s.panels[static_cast<std::size_t>(l)]);
  }
  s.prepared = true;
}

std::span<const float> Mlp::forward_grouped(const float* group_x, int groups, int group_dim,
                                            const float* row_x, int rows_per_group) {
  check_grouped(impl_->sizes_, "Mlp::forward_grouped", groups, group_dim, rows_per_group);
  impl_->parts_workers_ = 0;  // the parts of a begin_grouped_parts are gone with its scratch
  const Index rows = static_cast<Index>(groups) * rows_per_group;
  const Index out_dim = impl_->sizes_.back();
  grow(impl_->infer_out_, static_cast<std::size_t>(rows * out_dim));
  if (rows == 0) return {impl_->infer_out_.data(), 0};

  // The rows go through the network a chunk at a time, the chunks shared among the
  // threads (or, with one chunk, its slices and products are). With
  // several chunks each thread packs every layer's weights once for all of its chunks (layer
  // 0's row part, then W1, W2, ...), in its own copy: no serial packing, and no thread reads
  // panels from another core's cache. One chunk (CEM acting on one state) reads them in
  // place: packing would cost more than it saves there.
  const Index chunk = std::min<Index>(rows, kGroupedChunk);
  const int chunks = static_cast<int>((rows + chunk - 1) / chunk);
  const bool packed = chunks > 1;
  const int workers = std::min(impl_->threads_, chunks);
  const int gemm_threads = workers == 1 ? impl_->threads_ : 1;
  size_grouped_scratch(workers, groups, group_dim, rows_per_group, gemm_threads);
  auto run_chunk = [&](int c, int worker) {
    ChunkScratch& s = impl_->chunk_scratch_[static_cast<std::size_t>(worker)];
    prepare_chunk_weights(s, group_dim, packed);
    const Index first = static_cast<Index>(c) * chunk;
    forward_chunk(s, packed, group_x, group_dim, row_x, rows_per_group, first, std::min(chunk, rows - first),
                  gemm_threads, impl_->infer_out_.data() + first * out_dim);
  };
  detail::parallel_for(workers, chunks, run_chunk);
  return {impl_->infer_out_.data(), static_cast<std::size_t>(rows * out_dim)};
}

std::span<const int> Mlp::begin_grouped_parts(int workers, int groups, int group_dim, int rows_per_group) {
  check_grouped(impl_->sizes_, "Mlp::begin_grouped_parts", groups, group_dim, rows_per_group);
  if (workers < 1)
    throw std::invalid_argument("Mlp::begin_grouped_parts: expected at least 1 worker, got " + std::to_string(workers));
  const Index rows = static_cast<Index>(groups) * rows_per_group;
  auto& starts = impl_->part_starts_;
  starts.assign(1, 0);
  impl_->parts_workers_ = 0;
  if (rows == 0) return starts;
  if (rows > std::numeric_limits<int>::max())
    throw std::invalid_argument("Mlp::begin_grouped_parts: " + std::to_string(rows) + " rows do not fit an int");
  const Index chunk = size_grouped_scratch(workers, groups, group_dim, rows_per_group, 1);
  impl_->parts_packed_ = rows > chunk;
  if (impl_->parts_packed_) {
    // forward_grouped's chunks
    for (Index r = chunk; r < rows; r += chunk) starts.push_back(static_cast<int>(r));
    starts.push_back(static_cast<int>(rows));
  } else {
    // the one chunk's slices, the parts forward_grouped shares among its threads
    slice_starts(0, rows, rows_per_group, impl_->sizes_[0] - group_dim, starts);
  }
  impl_->parts_workers_ = workers;
  return starts;
}

void Mlp::forward_grouped_part(int worker, const float* group_x, int group_dim, const float* row_x,
                               int rows_per_group, int first, int n, float* out) {
  if (worker < 0 || worker >= impl_->parts_workers_)
    throw std::logic_error("Mlp::forward_grouped_part: worker " + std::to_string(worker) + " of " +
                           std::to_string(impl_->parts_workers_) + " made ready by begin_grouped_parts");
  if (n <= 0) return;
  ChunkScratch& s = impl_->chunk_scratch_[static_cast<std::size_t>(worker)];
  prepare_chunk_weights(s, group_dim, impl_->parts_packed_);
  forward_chunk(s, impl_->parts_packed_, group_x, group_dim, row_x, rows_per_group, first, n, 1, out);
}

void Mlp::forward_chunk(ChunkScratch& s, bool packed, const float* group_x, int group_dim, const float* row_x,
                        int rows_per_group, Index first, Index n, int gemm_threads, float* out_rows) {
  // s's buffers are sized (size_grouped_scratch) for the call's largest chunk
  const int layers = static_cast<int>(impl_->sizes_.size()) - 1;
  const int row_dim = impl_->sizes_[0] - group_dim;
  const Index h = impl_->sizes_[1];

  // the shared first-layer part of the groups the chunk's rows belong to, once per group:
  // group_pre = group_x W0[:, :group_dim]^T + b0 (with AVX-512 a group's row has the same
  // sums whichever chunk computes it, with however many other groups)
  const Index g_first = first / rows_per_group, g_count = (first + n - 1) / rows_per_group - g_first + 1;
  const auto w0_group = detail::prepared_b_in(s.gemm_ws, group_dim, h, impl_->params_.data() + impl_->w_offset_[0], impl_->sizes_[0], true);
  detail::gemm(g_count, group_x + g_first * group_dim, group_dim, false, w0_group, s.group_pre.data(), h,
               detail::Epilogue{.accumulate = false, .col_bias = impl_->params_.data() + impl_->b_offset_[0]});
  auto group_pre = [&](Index c) { return s.group_pre.data() + ((first + c) / rows_per_group - g_first) * h; };
  const Index ld = padded_ld(n);  // between feature rows

  // the chunk's row inputs, one feature per row
  const float* x = row_x + first * row_dim;
  for (Index r = 0; r < n; ++r)
    for (int j = 0; j < row_dim; ++j) s.rows_t[j * ld + r] = x[r * row_dim + j];

  // layer l's product for `cols` candidates, from `in` (its inputs' rows ld_in apart) into
  // `out` (rows ld_out apart), with its activation, on `threads` threads
  auto product = [&](int l, const float* in, Index ld_in, float* out, Index ld_out, detail::Epilogue e, Index cols,
                     int threads) {
    const Activation act = l + 1 == layers ? impl_->output_ : impl_->hidden_;
    const Index k = l == 0 ? row_dim : impl_->sizes_[l];
    e.relu = act == Activation::relu;
    const detail::PreparedB b{in, ld_in, false, k, cols};
    if (packed) {
      detail::gemm(detail::prepared_a_in(s.panels[static_cast<std::size_t>(l)], impl_->sizes_[l + 1], k), b, out, ld_out, e,
                   threads);
    } else {
      const float* w = impl_->params_.data() + impl_->w_offset_[l] + (l == 0 ? impl_->sizes_[0] - row_dim : 0);
      detail::gemm(impl_->sizes_[l + 1], w, impl_->sizes_[l], false, b, out, ld_out, e, threads);
    }
    if (act != Activation::relu && e.store_c) activate_rows(act, out, impl_->sizes_[l + 1], cols, ld_out);
  };

  // A last layer with one output (a critic's) on a ReLU or linear layer is folded into that
  // layer's stores: each candidate's value is summed as the layer's outputs are made, in one
  // chain over them in order (the sums of a product of its own, for up to 256 of them),
  // and those outputs are never stored
  const Index out_dim = impl_->sizes_.back();
  const bool fold = layers >= 3 && out_dim == 1 && (impl_->hidden_ == Activation::relu || impl_->hidden_ == Activation::identity);
  // the sums go to a 64-byte aligned buffer of the thread's own, so threads summing
  // different chunks never write to one cache line (slices of one chunk can, where a group
  // ends inside a line)
  float* dot = s.dot.data() + (-(reinterpret_cast<std::uintptr_t>(s.dot.data()) / sizeof(float)) & (kLdPad - 1));
  auto folded = [&](int l, detail::Epilogue e, Index c0, Index c1) {
    if (!fold || l != layers - 2) return e;
    std::fill(dot + c0, dot + c1, 0.0f);
    e.dot_weights = impl_->params_.data() + impl_->w_offset_[layers - 1];
    e.dot_out = dot + c0;
    e.store_c = false;
    return e;
  };

  // Layers 0 and 1 a slice of candidates at a time, the slices shared among the threads: a
  // slice's first-layer outputs stay in L1 for layer 1 instead of going out to the chunk's
  // buffer and back. A group as wide as a 32-column panel gets its shared part as its own
  // layer-0 product's row bias, so a slice never spans two of them; narrower groups' shared
  // parts are written first and the product added to them (the same sums either way).
  const bool per_group = rows_per_group >= kPanelColumns && row_dim > 0;  // slice_starts' rule
  slice_starts(first, n, rows_per_group, row_dim, s.slice_starts);
  const Index ld0 = layers >= 2 ? kSliceColumns : ld;
  auto run_slice = [&](int i, int worker) {
    const Index c0 = s.slice_starts[static_cast<std::size_t>(i)], c1 = s.slice_starts[static_cast<std::size_t>(i) + 1];
    float* y0 = layers >= 2 ? s.slice.data() + worker * h * kSliceColumns : s.a.data() + c0;
    const float* x0 = row_dim > 0 ? s.rows_t.data() + c0 : nullptr;  // no row part: a product of k = 0
    if (per_group) {
      const float* pre = group_pre(c0);
      product(0, x0, ld, y0, ld0, detail::Epilogue{.accumulate = false, .row_bias = pre}, c1 - c0, 1);
    } else {
      for (Index c = c0; c < c1; ++c) {
        const float* pre = group_pre(c);
        for (Index o = 0; o < h; ++o) y0[o * ld0 + c - c0] = pre[o];
      }
      product(0, x0, ld, y0, ld0, detail::Epilogue{.accumulate = true}, c1 - c0, 1);
    }
    if (layers >= 2) {
      const detail::Epilogue e{.accumulate = false, .row_bias = impl_->params_.data() + impl_->b_offset_[1]};
      product(1, y0, ld0, s.b.data() + c0, ld, folded(1, e, c0, c1), c1 - c0, 1);
    }
  };
  detail::parallel_for(gemm_threads, static_cast<int>(s.slice_starts.size()) - 1, run_slice);

  // the rest of the network over the whole chunk, ping-ponging between the two buffers
  float* y = layers >= 2 ? s.b.data() : s.a.data();
  for (int l = 2; l < layers - (fold ? 1 : 0); ++l) {
    float* in = y;
    y = y == s.a.data() ? s.b.data() : s.a.data();
    const detail::Epilogue e{.accumulate = false, .row_bias = impl_->params_.data() + impl_->b_offset_[l]};
    product(l, in, ld, y, ld, folded(l, e, 0, n), n, gemm_threads);
  }
  if (fold) {
    const float b = impl_->params_.data()[impl_->b_offset_[layers - 1]];
    for (Index r = 0; r < n; ++r) out_rows[r] = dot[r] + b;
    apply_activation(impl_->output_, {out_rows, static_cast<std::size_t>(n)});
    return;
  }

  // back to one row per candidate
  for (Index o = 0; o < out_dim; ++o)
    for (Index r = 0; r < n; ++r) out_rows[r * out_dim + o] = y[o * ld + r];
}

void Mlp::copy_from(const Mlp& src) {
  if (src.impl_->sizes_ != impl_->sizes_)
    throw std::invalid_argument("Mlp::copy_from: shapes differ (" + shape_text(sizes_u64(impl_->sizes_)) +
                                " vs " + shape_text(sizes_u64(src.impl_->sizes_)) + ")");
  std::copy(src.impl_->params_.begin(), src.impl_->params_.end(), impl_->params_.begin());
}

void Mlp::soft_update_from(const Mlp& src, float tau) {
  if (src.impl_->sizes_ != impl_->sizes_)
    throw std::invalid_argument("Mlp::soft_update_from: shapes differ (" +
                                shape_text(sizes_u64(impl_->sizes_)) + " vs " +
                                shape_text(sizes_u64(src.impl_->sizes_)) + ")");
  const float keep = 1.0f - tau;
  const float* from = src.impl_->params_.data();
  float* to = impl_->params_.data();
  for (std::size_t i = 0; i < impl_->params_.size(); ++i) to[i] = keep * to[i] + tau * from[i];
}

void Mlp::save(ArchiveWriter& out, std::string_view name) const {
  ArchiveWriter w = out.scope(name);
  const std::vector<std::uint64_t> sizes = sizes_u64(impl_->sizes_);
  w.put_u64("depth", sizes.size());
  w.put_u64s("sizes", sizes);
  const std::uint64_t acts[2] = {static_cast<std::uint64_t>(impl_->hidden_),
                                 static_cast<std::uint64_t>(impl_->output_)};
  w.put_u64s("activations", acts);
  w.put_floats("params", impl_->params_);
}

void Mlp::load(const ArchiveReader& in, std::string_view name) {
  const ArchiveReader r = in.scope(name);
  const std::vector<std::uint64_t> mine = sizes_u64(impl_->sizes_);

  // the stored shape must be this network's shape
  std::vector<std::uint64_t> stored(r.get_u64("depth"));
  if (stored.size() > 1024)
    throw ArchiveError("Mlp '" + std::string(name) + "': checkpoint claims " +
                       std::to_string(stored.size()) + " layer sizes");
  r.get_u64s("sizes", stored);
  if (stored != mine)
    throw ArchiveError("Mlp '" + std::string(name) + "': checkpoint holds a " + shape_text(stored) +
                       " network, this network is " + shape_text(mine));
  std::uint64_t acts[2];
  r.get_u64s("activations", acts);
  if (acts[0] != static_cast<std::uint64_t>(impl_->hidden_) ||
      acts[1] != static_cast<std::uint64_t>(impl_->output_))
    throw ArchiveError("Mlp '" + std::string(name) +
                       "': checkpoint activations differ from this network's");
  r.get_floats("params", impl_->params_);

  // activations of an earlier forward no longer match the parameters
  zero_grad();
  impl_->rows_ = -1;
}

}  // namespace xplore::nn
