// SPDX-License-Identifier: MIT
// 2-D convolution: im2col lowering, one GEMM per batch through Eigen's kernel with packing
// blocks the layer owns, and backward (weights, bias, input through col2im).
#include "xplore/nn/conv.h"

#include "gemm.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

namespace xplore::nn {
namespace {

using detail::Index;

using detail::gemm_add;
using detail::gemm_workspace;
using detail::grow;
using detail::is_gemv;

// ---- the lowering: short rows copied with widths known at compile time ----------------

// Calls f(std::integral_constant<int, N>) with N == n for n in 1 .. kMaxFixed, else with
// N == 0 (width known only at run time). The inner loops below run over a few dozen
// floats (a kernel row of channels, or one pixel's filters); with the width a constant the
// compiler turns each into a few vector moves instead of a loop with a scalar tail.
constexpr int kMaxFixed = 64;

template <int N = 1, typename F>
void with_width(Index n, F&& f) {
  if constexpr (N > kMaxFixed) {
    f(std::integral_constant<int, 0>{});
  } else {
    if (n == N) f(std::integral_constant<int, N>{});
    else with_width<N + 1>(n, std::forward<F>(f));
  }
}

// im2col: patch row (n, oy, ox) holds, kernel row by kernel row, the kernel * channels
// floats that lie side by side in the channels-last input
void im2col(const ConvShape& s, const float* __restrict x, Index rows, float* __restrict patches) {
  const Index span = static_cast<Index>(s.kernel) * s.channels;  // one kernel row of a patch
  with_width(span, [&](auto fixed) {
    constexpr int N = decltype(fixed)::value;
    const Index w = N ? N : span;
    // sizes in locals: the copies below may alias anything, so members would be reloaded
    const Index kernel = s.kernel, oh = s.out_height(), ow = s.out_width(), d = kernel * w;
    const Index step = static_cast<Index>(s.stride) * s.channels, row = static_cast<Index>(s.width) * s.channels;
    const Index image_size = s.input_dim(), down = static_cast<Index>(s.stride) * row;
    float* __restrict p = patches;
    for (Index n = 0; n < rows; ++n) {
      const float* image = x + n * image_size;
      for (Index oy = 0; oy < oh; ++oy) {
        const float* top = image + oy * down;
        for (Index ox = 0; ox < ow; ++ox, p += d) {
          for (Index ky = 0; ky < kernel; ++ky) {
            const float* __restrict src = top + ky * row + ox * step;
            float* __restrict dst = p + ky * w;
            if constexpr (N > 0) std::memcpy(dst, src, N * sizeof(float));  // inlined moves
            else for (Index j = 0; j < w; ++j) dst[j] = src[j];
          }
        }
      }
    }
  });
}

// dst[0, N) += src[0, N) in register-sized pieces: 16, then 8, 4 and single floats
// (GCC's vector types; each piece is one unaligned load, add and store). The adds are the
// scalar adds, element by element, so results do not depend on how they are grouped.
template <int N>
inline void add_row(float* __restrict dst, const float* __restrict src) {
  using V16 = float __attribute__((vector_size(64)));
  using V8 = float __attribute__((vector_size(32)));
  using V4 = float __attribute__((vector_size(16)));
  constexpr int kWide = N / 16 * 16;
  for (int j = 0; j < kWide; j += 16) {
    V16 a, b;
    std::memcpy(&a, dst + j, sizeof a);
    std::memcpy(&b, src + j, sizeof b);
    a += b;
    std::memcpy(dst + j, &a, sizeof a);
  }
  constexpr int j8 = kWide;
  if constexpr (N - j8 >= 8) {
    V8 a, b;
    std::memcpy(&a, dst + j8, sizeof a);
    std::memcpy(&b, src + j8, sizeof b);
    a += b;
    std::memcpy(dst + j8, &a, sizeof a);
  }
  constexpr int j4 = j8 + ((N - j8) / 8) * 8;
  if constexpr (N - j4 >= 4) {
    V4 a, b;
    std::memcpy(&a, dst + j4, sizeof a);
    std::memcpy(&b, src + j4, sizeof b);
    a += b;
    std::memcpy(dst + j4, &a, sizeof a);
  }
  constexpr int j1 = j4 + ((N - j4) / 4) * 4;
  for (int j = j1; j < N; ++j) dst[j] += src[j];
}

// col2im: dx = 0, then every patch value adds back into the input pixel it came from, in
// a fixed order. Neighbouring windows overlap (by kernel - stride pixels), and a window
// read soon after a partly overlapping one was written stalls on store forwarding; so
// each image goes in `phases` passes over columns ox = phase, phase + phases, ..., whose
// windows in one row are disjoint (in the next row they are the same windows, which
// forward cleanly).
void col2im(const ConvShape& s, const float* __restrict dpatches, Index rows, float* __restrict dx) {
  std::fill_n(dx, static_cast<std::size_t>(rows) * s.input_dim(), 0.0f);
  const Index span = static_cast<Index>(s.kernel) * s.channels;
  with_width(span, [&](auto fixed) {
    constexpr int N = decltype(fixed)::value;
    const Index w = N ? N : span;
    const Index kernel = s.kernel, oh = s.out_height(), ow = s.out_width(), d = kernel * w;
    const Index step = static_cast<Index>(s.stride) * s.channels, row = static_cast<Index>(s.width) * s.channels;
    const Index image_size = s.input_dim(), down = static_cast<Index>(s.stride) * row;
    const Index phases = std::min<Index>((kernel + s.stride - 1) / s.stride, ow);
    for (Index n = 0; n < rows; ++n) {
      float* image = dx + n * image_size;
      for (Index phase = 0; phase < phases; ++phase) {
        for (Index oy = 0; oy < oh; ++oy) {
          float* top = image + oy * down;
          const float* out_row = dpatches + (n * oh + oy) * ow * d;
          for (Index ox = phase; ox < ow; ox += phases) {
            const float* p = out_row + ox * d;
            for (Index ky = 0; ky < kernel; ++ky) {
              float* __restrict dst = top + ky * row + ox * step;
              const float* __restrict src = p + ky * w;
              if constexpr (N > 0) {
                add_row<N>(dst, src);
              } else {
                for (Index j = 0; j < w; ++j) dst[j] += src[j];
              }
            }
          }
        }
      }
    }
  });
}

// y (pixels x filters) = the bias in every row
void fill_bias(const float* __restrict bias, Index pixels, Index filters, float* __restrict y) {
  with_width(filters, [&](auto fixed) {
    constexpr int N = decltype(fixed)::value;
    const Index w = N ? N : filters;
    for (Index r = 0; r < pixels; ++r)
      for (Index k = 0; k < w; ++k) y[r * w + k] = bias[k];
  });
}

// db (filters) += the column sums of delta (pixels x filters), row after row
void add_column_sums(const float* __restrict delta, Index pixels, Index filters, float* __restrict db) {
  with_width(filters, [&](auto fixed) {
    constexpr int N = decltype(fixed)::value;
    if constexpr (N > 0) {
      // in a local array the sums stay in registers
      float acc[N];
      for (int k = 0; k < N; ++k) acc[k] = db[k];
      for (Index r = 0; r < pixels; ++r)
        for (int k = 0; k < N; ++k) acc[k] += delta[r * N + k];
      for (int k = 0; k < N; ++k) db[k] = acc[k];
    } else {
      for (Index r = 0; r < pixels; ++r)
        for (Index k = 0; k < filters; ++k) db[k] += delta[r * filters + k];
    }
  });
}

// ---- element-wise work: plain loops, so every element takes the same code path --------

// delta = dy * f'(pre) for y = f(pre), written in terms of the layer output y
void derivative_times(Activation act, float* __restrict delta, const float* __restrict dy, const float* __restrict y,
                      std::size_t n) {
  switch (act) {
    case Activation::identity:
      std::memcpy(delta, dy, n * sizeof(float));
      break;
    case Activation::relu:
      for (std::size_t i = 0; i < n; ++i) delta[i] = y[i] > 0.0f ? dy[i] : 0.0f;
      break;
    case Activation::tanh:
      for (std::size_t i = 0; i < n; ++i) delta[i] = dy[i] * (1.0f - y[i] * y[i]);
      break;
    case Activation::sigmoid:
      for (std::size_t i = 0; i < n; ++i) delta[i] = dy[i] * (y[i] * (1.0f - y[i]));
      break;
  }
}

std::vector<std::uint64_t> shape_u64(const ConvShape& s) {
  return {static_cast<std::uint64_t>(s.height), static_cast<std::uint64_t>(s.width),
          static_cast<std::uint64_t>(s.channels), static_cast<std::uint64_t>(s.filters),
          static_cast<std::uint64_t>(s.kernel), static_cast<std::uint64_t>(s.stride)};
}

std::string describe_u64(const std::vector<std::uint64_t>& s) {
  return std::to_string(s[0]) + "x" + std::to_string(s[1]) + "x" + std::to_string(s[2]) + " -> " +
         std::to_string(s[3]) + " " + std::to_string(s[4]) + "x" + std::to_string(s[4]) + "/" + std::to_string(s[5]);
}

// the filters' floats: filters rows of kernel * kernel * channels
std::size_t weight_size(const ConvShape& s) { return static_cast<std::size_t>(s.filters) * s.patch_dim(); }

}  // namespace

std::string describe(const ConvShape& shape) { return describe_u64(shape_u64(shape)); }

struct Conv2d::Impl {
  ConvShape shape_;
  Activation activation_ = Activation::identity;
  std::vector<float> params_, grads_;
  int rows_ = -1;                // images of the last forward; -1 before any
  int threads_ = 1;
  int reserved_rows_ = 0;        // every buffer below holds this many images' worth
  std::vector<float> patches_;   // (rows * out pixels) x patch_dim, the im2col of the input
  std::vector<float> out_;       // (rows * out pixels) x filters, the layer output
  std::vector<float> delta_;     // backward: dL/d(pre-activation), like out_
  std::vector<float> dpatches_;  // backward: dL/dpatches, like patches_
  std::vector<float> dweight_t_; // backward: dL/dW transposed (patch_dim x filters)
  std::vector<float> gemm_ws_;   // packing blocks for the matrix products
};

Conv2d::Conv2d() = default;
XPLORE_PIMPL_MEMBERS_DEFAULT(Conv2d);

Conv2d::Conv2d(const ConvShape& shape, Activation activation) {
  const ConvShape& s = shape;
  if (s.height <= 0 || s.width <= 0 || s.channels <= 0 || s.filters <= 0 || s.kernel <= 0 || s.stride <= 0)
    throw std::invalid_argument("Conv2d: every size must be positive, got " + describe(s));
  if (s.kernel > s.height || s.kernel > s.width)
    throw std::invalid_argument("Conv2d: a " + std::to_string(s.kernel) + "x" + std::to_string(s.kernel) +
                                " kernel does not fit in a " + std::to_string(s.height) + "x" +
                                std::to_string(s.width) + " image ('valid' padding)");
  Impl& d = *impl_;
  d.shape_ = shape;
  d.activation_ = activation;
  d.params_.assign(weight_size(s) + static_cast<std::size_t>(s.filters), 0.0f);
  d.grads_.assign(d.params_.size(), 0.0f);
  d.dweight_t_.assign(weight_size(s), 0.0f);
}

const ConvShape& Conv2d::shape() const { return impl_->shape_; }
Activation Conv2d::activation() const { return impl_->activation_; }
int Conv2d::input_dim() const { return impl_->shape_.input_dim(); }
int Conv2d::output_dim() const { return impl_->shape_.output_dim(); }
std::size_t Conv2d::num_params() const { return impl_->params_.size(); }
std::span<float> Conv2d::params() { return impl_->params_; }
std::span<const float> Conv2d::params() const { return impl_->params_; }
std::span<float> Conv2d::grads() { return impl_->grads_; }
std::span<const float> Conv2d::grads() const { return impl_->grads_; }
std::span<float> Conv2d::weight() {
  Impl& self = *impl_;
  return std::span<float>(self.params_).first(self.params_.empty() ? 0 : weight_size(self.shape_));
}
std::span<float> Conv2d::bias() {
  Impl& self = *impl_;
  return std::span<float>(self.params_).subspan(self.params_.empty() ? 0 : weight_size(self.shape_));
}
int Conv2d::threads() const { return impl_->threads_; }

void Conv2d::init(Rng& rng) {
  const float bound = 1.0f / std::sqrt(static_cast<float>(impl_->shape_.patch_dim()));
  for (float& w : weight()) w = rng.uniform(-bound, bound);
  for (float& b : bias()) b = rng.uniform(-bound, bound);
}

void Conv2d::reserve(int rows) {
  Impl& self = *impl_;
  if (rows <= self.reserved_rows_) return;
  const Index per_image = static_cast<Index>(self.shape_.out_height()) * self.shape_.out_width();
  const Index d = self.shape_.patch_dim(), f = self.shape_.filters;
  const Index pixels = static_cast<Index>(rows) * per_image;
  grow(self.patches_, static_cast<std::size_t>(pixels * d));
  grow(self.dpatches_, static_cast<std::size_t>(pixels * d));
  grow(self.out_, static_cast<std::size_t>(pixels * f));
  grow(self.delta_, static_cast<std::size_t>(pixels * f));
  // the three products of forward and backward, as gemm_add sees them, at every batch size
  // up to rows (a kernel's workspace need not grow monotonically with the problem)
  std::size_t ws = 0;
  for (Index r = 1; r <= rows; ++r) {
    const Index m = r * per_image;
    if (!is_gemv(m, f, false, true, d, d, f)) ws = std::max(ws, gemm_workspace(m, f, d, true));
    if (!is_gemv(d, f, true, false, d, f, f)) ws = std::max(ws, gemm_workspace(d, f, m, false));
    if (!is_gemv(m, d, false, false, f, d, d)) ws = std::max(ws, gemm_workspace(m, d, f, false));
  }
  grow(self.gemm_ws_, ws);
  self.reserved_rows_ = rows;
}

std::span<const float> Conv2d::forward(const float* x, int rows) {
  Impl& self = *impl_;
  if (self.params_.empty()) throw std::logic_error("Conv2d::forward: the layer has no shape");
  if (rows < 0) throw std::invalid_argument("Conv2d::forward: negative row count");
  self.rows_ = rows;
  const ConvShape& s = self.shape_;
  const Index oh = s.out_height(), ow = s.out_width(), d = s.patch_dim(), f = s.filters;
  const Index pixels = static_cast<Index>(rows) * oh * ow;
  reserve(rows);

  im2col(s, x, rows, self.patches_.data());

  // out = patches W^T + b, one product for the whole batch
  float* y = self.out_.data();
  const float* b = self.params_.data() + weight_size(self.shape_);
  fill_bias(b, pixels, f, y);
  gemm_add(pixels, f, d, self.patches_.data(), d, false, self.params_.data(), d, true, y, f, self.gemm_ws_, self.threads_);
  const std::size_t n_out = static_cast<std::size_t>(pixels * f);
  apply_activation(self.activation_, {y, n_out});
  return {y, n_out};
}

void Conv2d::backward(const float* dy, float* dx) {
  Impl& self = *impl_;
  if (self.rows_ < 0) throw std::logic_error("Conv2d::backward: no forward pass to go back through");
  if (self.rows_ == 0) return;
  const ConvShape& s = self.shape_;
  const Index oh = s.out_height(), ow = s.out_width(), d = s.patch_dim(), f = s.filters;
  const Index pixels = static_cast<Index>(self.rows_) * oh * ow;
  const std::size_t n_out = static_cast<std::size_t>(pixels * f);

  // delta = dL/d(pre-activation), one row of filters per output pixel
  derivative_times(self.activation_, self.delta_.data(), dy, self.out_.data(), n_out);

  // dW += delta^T patches, computed as its transpose patches^T delta (patch_dim x filters),
  // which suits Eigen's kernel better (measured about 15% faster on MinAtar's shapes), then
  // added into the filters-major gradient; db += column sums of delta
  std::fill(self.dweight_t_.begin(), self.dweight_t_.end(), 0.0f);
  gemm_add(d, f, pixels, self.patches_.data(), d, true, self.delta_.data(), f, false, self.dweight_t_.data(), f, self.gemm_ws_, self.threads_);
  float* dw = self.grads_.data();
  for (Index k = 0; k < f; ++k)
    for (Index j = 0; j < d; ++j) dw[k * d + j] += self.dweight_t_[static_cast<std::size_t>(j * f + k)];
  add_column_sums(self.delta_.data(), pixels, f, self.grads_.data() + weight_size(self.shape_));
  if (!dx) return;

  // dpatches = delta W, then col2im: every patch value adds back into the pixel it came from
  std::fill_n(self.dpatches_.data(), static_cast<std::size_t>(pixels * d), 0.0f);
  gemm_add(pixels, d, f, self.delta_.data(), f, false, self.params_.data(), d, false, self.dpatches_.data(), d, self.gemm_ws_, self.threads_);
  col2im(s, self.dpatches_.data(), self.rows_, dx);
}

void Conv2d::zero_grad() { std::fill(impl_->grads_.begin(), impl_->grads_.end(), 0.0f); }

void Conv2d::set_threads(int threads) {
  if (threads < 1)
    throw std::invalid_argument("Conv2d::set_threads: expected at least 1 thread, got " + std::to_string(threads));
  impl_->threads_ = threads;
}

void Conv2d::copy_from(const Conv2d& src) {
  Impl& self = *impl_;
  if (!(src.impl_->shape_ == self.shape_))
    throw std::invalid_argument("Conv2d::copy_from: shapes differ (" + describe(self.shape_) + " vs " +
                                describe(src.impl_->shape_) + ")");
  std::copy(src.impl_->params_.begin(), src.impl_->params_.end(), self.params_.begin());
}

void Conv2d::soft_update_from(const Conv2d& src, float tau) {
  Impl& self = *impl_;
  if (!(src.impl_->shape_ == self.shape_))
    throw std::invalid_argument("Conv2d::soft_update_from: shapes differ (" + describe(self.shape_) + " vs " +
                                describe(src.impl_->shape_) + ")");
  const float keep = 1.0f - tau;
  const float* from = src.impl_->params_.data();
  float* to = self.params_.data();
  for (std::size_t i = 0; i < self.params_.size(); ++i) to[i] = keep * to[i] + tau * from[i];
}

void Conv2d::save(ArchiveWriter& out, std::string_view name) const {
  const Impl& self = *impl_;
  ArchiveWriter w = out.scope(name);
  w.put_u64s("shape", shape_u64(self.shape_));
  w.put_u64("activation", static_cast<std::uint64_t>(self.activation_));
  w.put_floats("params", self.params_);
}

void Conv2d::load(const ArchiveReader& in, std::string_view name) {
  Impl& self = *impl_;
  const ArchiveReader r = in.scope(name);
  std::vector<std::uint64_t> stored(6);
  r.get_u64s("shape", stored);
  const std::vector<std::uint64_t> mine = shape_u64(self.shape_);
  if (stored != mine)
    throw ArchiveError("Conv2d '" + std::string(name) + "': checkpoint holds a " + describe_u64(stored) +
                       " convolution, this layer is " + describe_u64(mine));
  if (r.get_u64("activation") != static_cast<std::uint64_t>(self.activation_))
    throw ArchiveError("Conv2d '" + std::string(name) + "': checkpoint activation differs from this layer's");
  r.get_floats("params", self.params_);

  // the state of an earlier forward no longer matches the parameters
  zero_grad();
  self.rows_ = -1;
}

}  // namespace xplore::nn
