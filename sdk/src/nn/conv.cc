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

}  // namespace

std::string describe(const ConvShape& shape) { return describe_u64(shape_u64(shape)); }

Conv2d::Conv2d(const ConvShape& shape, Activation activation) : shape_(shape), activation_(activation) {
  const ConvShape& s = shape_;
  if (s.height <= 0 || s.width <= 0 || s.channels <= 0 || s.filters <= 0 || s.kernel <= 0 || s.stride <= 0)
    throw std::invalid_argument("Conv2d: every size must be positive, got " + describe(s));
  if (s.kernel > s.height || s.kernel > s.width)
    throw std::invalid_argument("Conv2d: a " + std::to_string(s.kernel) + "x" + std::to_string(s.kernel) +
                                " kernel does not fit in a " + std::to_string(s.height) + "x" +
                                std::to_string(s.width) + " image ('valid' padding)");
  params_.assign(weight_size() + static_cast<std::size_t>(s.filters), 0.0f);
  grads_.assign(params_.size(), 0.0f);
  dweight_t_.assign(weight_size(), 0.0f);
}

void Conv2d::init(Rng& rng) {
  const float bound = 1.0f / std::sqrt(static_cast<float>(shape_.patch_dim()));
  for (float& w : weight()) w = rng.uniform(-bound, bound);
  for (float& b : bias()) b = rng.uniform(-bound, bound);
}

void Conv2d::reserve(int rows) {
  if (rows <= reserved_rows_) return;
  const Index per_image = static_cast<Index>(shape_.out_height()) * shape_.out_width();
  const Index d = shape_.patch_dim(), f = shape_.filters;
  const Index pixels = static_cast<Index>(rows) * per_image;
  grow(patches_, static_cast<std::size_t>(pixels * d));
  grow(dpatches_, static_cast<std::size_t>(pixels * d));
  grow(out_, static_cast<std::size_t>(pixels * f));
  grow(delta_, static_cast<std::size_t>(pixels * f));
  // the three products of forward and backward, as gemm_add sees them, at every batch size
  // up to rows (a kernel's workspace need not grow monotonically with the problem)
  std::size_t ws = 0;
  for (Index r = 1; r <= rows; ++r) {
    const Index m = r * per_image;
    if (!is_gemv(m, f, false, true, d, d, f)) ws = std::max(ws, gemm_workspace(m, f, d, true));
    if (!is_gemv(d, f, true, false, d, f, f)) ws = std::max(ws, gemm_workspace(d, f, m, false));
    if (!is_gemv(m, d, false, false, f, d, d)) ws = std::max(ws, gemm_workspace(m, d, f, false));
  }
  grow(gemm_ws_, ws);
  reserved_rows_ = rows;
}

std::span<const float> Conv2d::forward(const float* x, int rows) {
  if (params_.empty()) throw std::logic_error("Conv2d::forward: the layer has no shape");
  if (rows < 0) throw std::invalid_argument("Conv2d::forward: negative row count");
  rows_ = rows;
  const ConvShape& s = shape_;
  const Index oh = s.out_height(), ow = s.out_width(), d = s.patch_dim(), f = s.filters;
  const Index pixels = static_cast<Index>(rows) * oh * ow;
  reserve(rows);

  im2col(s, x, rows, patches_.data());

  // out = patches W^T + b, one product for the whole batch
  float* y = out_.data();
  const float* b = params_.data() + weight_size();
  fill_bias(b, pixels, f, y);
  gemm_add(pixels, f, d, patches_.data(), d, false, params_.data(), d, true, y, f, gemm_ws_, threads_);
  const std::size_t n_out = static_cast<std::size_t>(pixels * f);
  apply_activation(activation_, {y, n_out});
  return {y, n_out};
}

void Conv2d::backward(const float* dy, float* dx) {
  if (rows_ < 0) throw std::logic_error("Conv2d::backward: no forward pass to go back through");
  if (rows_ == 0) return;
  const ConvShape& s = shape_;
  const Index oh = s.out_height(), ow = s.out_width(), d = s.patch_dim(), f = s.filters;
  const Index pixels = static_cast<Index>(rows_) * oh * ow;
  const std::size_t n_out = static_cast<std::size_t>(pixels * f);

  // delta = dL/d(pre-activation), one row of filters per output pixel
  derivative_times(activation_, delta_.data(), dy, out_.data(), n_out);

  // dW += delta^T patches, computed as its transpose patches^T delta (patch_dim x filters),
  // which suits Eigen's kernel better (measured about 15% faster on MinAtar's shapes), then
  // added into the filters-major gradient; db += column sums of delta
  std::fill(dweight_t_.begin(), dweight_t_.end(), 0.0f);
  gemm_add(d, f, pixels, patches_.data(), d, true, delta_.data(), f, false, dweight_t_.data(), f, gemm_ws_, threads_);
  float* dw = grads_.data();
  for (Index k = 0; k < f; ++k)
    for (Index j = 0; j < d; ++j) dw[k * d + j] += dweight_t_[static_cast<std::size_t>(j * f + k)];
  add_column_sums(delta_.data(), pixels, f, grads_.data() + weight_size());
  if (!dx) return;

  // dpatches = delta W, then col2im: every patch value adds back into the pixel it came from
  std::fill_n(dpatches_.data(), static_cast<std::size_t>(pixels * d), 0.0f);
  gemm_add(pixels, d, f, delta_.data(), f, false, params_.data(), d, false, dpatches_.data(), d, gemm_ws_, threads_);
  col2im(s, dpatches_.data(), rows_, dx);
}

void Conv2d::zero_grad() { std::fill(grads_.begin(), grads_.end(), 0.0f); }

void Conv2d::set_threads(int threads) {
  if (threads < 1)
    throw std::invalid_argument("Conv2d::set_threads: expected at least 1 thread, got " + std::to_string(threads));
  threads_ = threads;
}

void Conv2d::copy_from(const Conv2d& src) {
  if (!(src.shape_ == shape_))
    throw std::invalid_argument("Conv2d::copy_from: shapes differ (" + describe(shape_) + " vs " +
                                describe(src.shape_) + ")");
  std::copy(src.params_.begin(), src.params_.end(), params_.begin());
}

void Conv2d::soft_update_from(const Conv2d& src, float tau) {
  if (!(src.shape_ == shape_))
    throw std::invalid_argument("Conv2d::soft_update_from: shapes differ (" + describe(shape_) + " vs " +
                                describe(src.shape_) + ")");
  const float keep = 1.0f - tau;
  const float* from = src.params_.data();
  float* to = params_.data();
  for (std::size_t i = 0; i < params_.size(); ++i) to[i] = keep * to[i] + tau * from[i];
}

void Conv2d::save(ArchiveWriter& out, std::string_view name) const {
  ArchiveWriter w = out.scope(name);
  w.put_u64s("shape", shape_u64(shape_));
  w.put_u64("activation", static_cast<std::uint64_t>(activation_));
  w.put_floats("params", params_);
}

void Conv2d::load(const ArchiveReader& in, std::string_view name) {
  const ArchiveReader r = in.scope(name);
  std::vector<std::uint64_t> stored(6);
  r.get_u64s("shape", stored);
  const std::vector<std::uint64_t> mine = shape_u64(shape_);
  if (stored != mine)
    throw ArchiveError("Conv2d '" + std::string(name) + "': checkpoint holds a " + describe_u64(stored) +
                       " convolution, this layer is " + describe_u64(mine));
  if (r.get_u64("activation") != static_cast<std::uint64_t>(activation_))
    throw ArchiveError("Conv2d '" + std::string(name) + "': checkpoint activation differs from this layer's");
  r.get_floats("params", params_);

  // the state of an earlier forward no longer matches the parameters
  zero_grad();
  rows_ = -1;
}

}  // namespace xplore::nn
