// SPDX-License-Identifier: MIT
// The AVX-512 GEMM of gemm.h: a 12 x 32 register-blocked kernel (24 accumulators) over
// A read in place (or from panels packed 12 rows at a time) and row-major B, in k blocks
// of 256. Compiled for AVX-512 by the target pragma below, which covers this file's own
// functions only: the headers' inline functions and templates, included before it, stay
// baseline code, so no copy of them the linker may keep for the whole library holds an
// AVX-512 instruction. gemm.cc calls into it only on a CPU that has AVX-512.
#include <immintrin.h>

#include <algorithm>
#include <cstdint>
#include <vector>

#include "gemm.h"
#include "parallel.h"

// GCC 12 warns about _mm512_undefined_ps inside its own AVX-512 intrinsics (a false
// positive, raised where they are inlined)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC target("avx512f,fma")

namespace xplore::nn::detail {
namespace avx512 {
namespace {

constexpr Index kMr = 12;   // rows of c per kernel call
constexpr Index kNr = 32;   // columns of c per kernel call: two vectors
constexpr Index kKc = 256;  // k per pass: a packed A panel (12 KiB) stays in L1
constexpr Index kMc = 20 * kMr;  // rows per pass over B's panels: their packed A (240 KiB) stays in L2
constexpr double kMinMacsPerThread = 1 << 20;  // a thread's least work: about 5 us
constexpr Index kLanes = 16;

Index round_up(Index x, Index to) { return (x + to - 1) / to * to; }

__mmask16 lanes_mask(Index n) { return n >= kLanes ? __mmask16(0xffff) : __mmask16((1u << n) - 1u); }

// r[0..16) = the 16 x 16 tile whose row i is r[i], transposed in registers
[[gnu::always_inline]] inline void transpose16(__m512 r[16]) {
  __m512 t[16];
  for (int i = 0; i < 16; i += 2) {
    t[i] = _mm512_unpacklo_ps(r[i], r[i + 1]);
    t[i + 1] = _mm512_unpackhi_ps(r[i], r[i + 1]);
  }
  for (int i = 0; i < 16; i += 4)
    for (int h = 0; h < 2; ++h) {
      const __m512d x = _mm512_castps_pd(t[i + h]), y = _mm512_castps_pd(t[i + 2 + h]);
      r[i + 2 * h] = _mm512_castpd_ps(_mm512_unpacklo_pd(x, y));
      r[i + 2 * h + 1] = _mm512_castpd_ps(_mm512_unpackhi_pd(x, y));
    }
  // now r[4q + w] holds, in each 128-bit lane L, elements (4q..4q+3, 4L + w): gather the
  // lanes across groups of four rows
  for (int w = 0; w < 4; ++w) {
    const __m512 a = r[w], b = r[4 + w], c = r[8 + w], d = r[12 + w];
    const __m512 ab_lo = _mm512_shuffle_f32x4(a, b, 0x44), ab_hi = _mm512_shuffle_f32x4(a, b, 0xee);
    const __m512 cd_lo = _mm512_shuffle_f32x4(c, d, 0x44), cd_hi = _mm512_shuffle_f32x4(c, d, 0xee);
    t[w] = _mm512_shuffle_f32x4(ab_lo, cd_lo, 0x88);
    t[4 + w] = _mm512_shuffle_f32x4(ab_lo, cd_lo, 0xdd);
    t[8 + w] = _mm512_shuffle_f32x4(ab_hi, cd_hi, 0x88);
    t[12 + w] = _mm512_shuffle_f32x4(ab_hi, cd_hi, 0xdd);
  }
  for (int i = 0; i < 16; ++i) r[i] = t[i];
}

// rows [i0, i0 + rows) and k [k0, k0 + kc) of op(a) into panel[kk * kMr + r], rows past
// `rows` zero
void pack_a(const float* a, Index lda, bool ta, Index i0, Index rows, Index k0, Index kc, float* panel) {
  const __mmask16 row_mask = lanes_mask(rows), panel_mask = lanes_mask(kMr);
  if (ta) {  // op(a)(i, kk) = a[kk * lda + i]: each k holds the rows side by side
    for (Index kk = 0; kk < kc; ++kk)
      _mm512_mask_storeu_ps(panel + kk * kMr, panel_mask,
                            _mm512_maskz_loadu_ps(row_mask, a + (k0 + kk) * lda + i0));
    return;
  }
  // op(a)(i, kk) = a[i * lda + kk]: 16 k of every row at a time, transposed in registers
  Index kk = 0;
  for (; kk + kLanes <= kc; kk += kLanes) {
    __m512 r[16];
    for (Index q = 0; q < 16; ++q)
      r[q] = q < rows ? _mm512_loadu_ps(a + (i0 + q) * lda + k0 + kk) : _mm512_setzero_ps();
    transpose16(r);
    for (Index q = 0; q < 16; ++q) _mm512_mask_storeu_ps(panel + (kk + q) * kMr, panel_mask, r[q]);
  }
  for (; kk < kc; ++kk)
    for (Index r = 0; r < kMr; ++r) panel[kk * kMr + r] = r < rows ? a[(i0 + r) * lda + k0 + kk] : 0.0f;
}

// What one kernel call does with its sums (see Epilogue): row_bias is at the call's first
// row, col_bias at its first column
struct Store {
  bool load_c;
  const float* row_bias;
  const float* col_bias;
  bool relu;
  const float* keep;      // at the call's first row and column, rows ldc apart
  const float* dot_w;     // at the call's first row (Epilogue::dot_weights)
  float* dot;             // at the call's first column (Epilogue::dot_out)
  bool store_c;
};

// the same store for a call j columns further right
Store at_column(Store s, Index j) {
  if (s.col_bias) s.col_bias += j;
  if (s.keep) s.keep += j;
  if (s.dot) s.dot += j;
  return s;
}

// Where a kernel call reads its MR rows of op(A) for k block [k0, k0 + kc): element (r, kk)
// at p[kk * step + r] (k-major: a packed panel, step kMr, or a transposed A read in place,
// step lda), or at p[r * step + kk] (row-major: an A read in place, step lda, full 12-row
// blocks only). The same values in the same order either way, so the same sums.
struct APanel {
  const float* p;
  Index step;
  bool row_major;
};

// The epilogue of a kernel call on its sums acc[v][r] (rows [0, live) of c; kAllRows:
// live == MR), one step at a time over the whole tile in registers, so each of the
// store's options is tested once per call rather than once per vector. Every value goes
// through the same operations in the same order as in one pass: [+ c] [+ row bias]
// [+ column bias] [ReLU] [keep mask] [into the dot, rows in order], then the store.
template <int MR, int NV, bool kFull, bool kAllRows>
[[gnu::always_inline]] inline void finish(__m512 (&acc)[NV][MR], float* c, Index ldc, int live, const __mmask16* m,
                                          const Store& store) {
  auto load = [&](const float* p, int v) {
    return kFull ? _mm512_loadu_ps(p + v * kLanes) : _mm512_maskz_loadu_ps(m[v], p + v * kLanes);
  };
  auto each = [&](auto&& step) {
#pragma GCC unroll 12
    for (int r = 0; r < MR; ++r)
      if (kAllRows || r < live)
        for (int v = 0; v < NV; ++v) step(r, v);
  };
  const __m512 zero = _mm512_setzero_ps();
  if (store.load_c) each([&](int r, int v) { acc[v][r] = _mm512_add_ps(acc[v][r], load(c + r * ldc, v)); });
  if (store.row_bias)
    each([&](int r, int v) { acc[v][r] = _mm512_add_ps(acc[v][r], _mm512_set1_ps(store.row_bias[r])); });
  if (store.col_bias) {
    __m512 cb[NV];
    for (int v = 0; v < NV; ++v) cb[v] = load(store.col_bias, v);
    each([&](int r, int v) { acc[v][r] = _mm512_add_ps(acc[v][r], cb[v]); });
  }
  if (store.relu) each([&](int r, int v) { acc[v][r] = _mm512_max_ps(acc[v][r], zero); });
  if (store.keep)
    each([&](int r, int v) {
      const __mmask16 positive = _mm512_cmp_ps_mask(load(store.keep + r * ldc, v), zero, _CMP_GT_OQ);
      acc[v][r] = _mm512_maskz_mov_ps(positive, acc[v][r]);
    });
  if (store.dot) {
    __m512 dot[NV];
    for (int v = 0; v < NV; ++v) dot[v] = load(store.dot, v);
    each([&](int r, int v) { dot[v] = _mm512_fmadd_ps(_mm512_set1_ps(store.dot_w[r]), acc[v][r], dot[v]); });
    for (int v = 0; v < NV; ++v) {
      if (kFull) _mm512_storeu_ps(store.dot + v * kLanes, dot[v]);
      else _mm512_mask_storeu_ps(store.dot + v * kLanes, m[v], dot[v]);
    }
  }
  if (!store.store_c) return;
  each([&](int r, int v) {
    if (kFull) _mm512_storeu_ps(c + r * ldc + v * kLanes, acc[v][r]);
    else _mm512_mask_storeu_ps(c + r * ldc + v * kLanes, m[v], acc[v][r]);
  });
}

// c[0..MR) x [0..16 NV) = [c +] op(A) rows (MR x kc) * b (kc x 16 NV at stride ldb)
// [+ biases], ReLU, keep mask, into the dot (see finish); only `rows` rows of c are
// written, and none without store_c; kFull: all 16 NV columns are there (else masks
// m[0..NV) say which). NV = 2 is the 12 x 32 tile; NV = 1 serves a
// last panel of at most 16 columns without computing a wasted second half.
template <int MR, int NV, bool kFull, bool kRowMajor>
void kernel(Index kc, const float* a, Index a_step, const float* b, Index ldb, const __mmask16* m, float* c,
            Index ldc, Index rows, const Store& store) {
  auto load = [&](const float* p, int v) {
    return kFull ? _mm512_loadu_ps(p + v * kLanes) : _mm512_maskz_loadu_ps(m[v], p + v * kLanes);
  };
  __m512 acc[NV][MR];
#pragma GCC unroll 12
  for (int r = 0; r < MR; ++r)
    for (int v = 0; v < NV; ++v) acc[v][r] = _mm512_setzero_ps();
  // row-major: rows 3q, 3q + 1, 3q + 2 at row[q] + 0, a_step, 2 a_step (few registers)
  const float* row[MR / 3];
  for (int q = 0; q < MR / 3; ++q) row[q] = a + (kRowMajor ? 3 * q * a_step : 0);
#pragma GCC unroll 2
  for (Index kk = 0; kk < kc; ++kk) {
    __m512 bv[NV];
    for (int v = 0; v < NV; ++v) bv[v] = load(b, v);
#pragma GCC unroll 12
    for (int r = 0; r < MR; ++r) {
      const __m512 x = _mm512_set1_ps(kRowMajor ? row[r / 3][kk + (r % 3) * a_step] : a[r]);
      for (int v = 0; v < NV; ++v) acc[v][r] = _mm512_fmadd_ps(x, bv[v], acc[v][r]);
    }
    b += ldb;
    if (!kRowMajor) a += a_step;
  }
  if (rows >= MR) finish<MR, NV, kFull, true>(acc, c, ldc, MR, m, store);
  else finish<MR, NV, kFull, false>(acc, c, ldc, static_cast<int>(rows), m, store);
}

// One row of c (a layer with one output, as c^T): c[0, n) = [c +] a[0, kc) (a panel's
// first row, stride kMr) * b [+ biases], 128 columns at a time, so eight independent sums
// hide the FMA latency that a 1 x 32 tile would wait on. Same sums and the same epilogue
// (finish) as kernel<MR>.
void kernel_one_row(Index kc, const float* panel, const PreparedB& b, Index k0, float* c, const Store& store) {
  constexpr int kVectors = 8;
  const float* b_rows = b.data + k0 * b.ld;
  for (Index j = 0; j < b.n; j += kVectors * kLanes) {
    __mmask16 mask[kVectors];
    for (int v = 0; v < kVectors; ++v) mask[v] = lanes_mask(std::max<Index>(0, b.n - j - v * kLanes));
    __m512 acc[kVectors][1];
    for (int v = 0; v < kVectors; ++v) acc[v][0] = _mm512_setzero_ps();
    const float* bk = b_rows + j;
    for (Index kk = 0; kk < kc; ++kk, bk += b.ld) {
      const __m512 x = _mm512_set1_ps(panel[kk * kMr]);
#pragma GCC unroll 8
      for (int v = 0; v < kVectors; ++v)
        acc[v][0] = _mm512_fmadd_ps(x, _mm512_maskz_loadu_ps(mask[v], bk + v * kLanes), acc[v][0]);
    }
    finish<1, kVectors, false, true>(acc, c + j, 0, 1, mask, at_column(store, j));
  }
}

// One block of up to 12 rows by one 32-column panel (at column j) for one k block, with
// the smallest kernel that covers the rows (12, 8 or 4) and the columns (32 or 16): the
// same sums, fewer wasted lanes
template <int NV, bool kFull>
void tile_rows(Index kc, const APanel& a, const float* bj, Index ldb, const __mmask16* m, float* c, Index ldc,
               Index rows, const Store& store) {
  if (a.row_major) kernel<12, NV, kFull, true>(kc, a.p, a.step, bj, ldb, m, c, ldc, rows, store);
  else if (rows > 8) kernel<12, NV, kFull, false>(kc, a.p, a.step, bj, ldb, m, c, ldc, rows, store);
  else if (rows > 4) kernel<8, NV, kFull, false>(kc, a.p, a.step, bj, ldb, m, c, ldc, rows, store);
  else kernel<4, NV, kFull, false>(kc, a.p, a.step, bj, ldb, m, c, ldc, rows, store);
}

void tile(Index kc, const APanel& a, const PreparedB& b, Index k0, Index j, float* c, Index ldc, Index rows,
          const Store& store_at_0) {
  const float* bj = b.data + k0 * b.ld + j;
  const Store store = at_column(store_at_0, j);
  const Index left = b.n - j;
  const __mmask16 m[2] = {lanes_mask(left), lanes_mask(std::max<Index>(0, left - kLanes))};
  if (left >= kNr) tile_rows<2, true>(kc, a, bj, b.ld, m, c + j, ldc, rows, store);
  else if (left > kLanes) tile_rows<2, false>(kc, a, bj, b.ld, m, c + j, ldc, rows, store);
  else if (left == kLanes) tile_rows<1, true>(kc, a, bj, b.ld, m, c + j, ldc, rows, store);
  else tile_rows<1, false>(kc, a, bj, b.ld, m, c + j, ldc, rows, store);
}

// Rows [i_begin, i_end) of c, every column, every k block, in 12-row blocks, kMc rows at
// a time. For each k block and 32-column panel of B, every block of those rows goes through
// before the next panel, so the panel (32 x 256 floats) stays in L1 while A's rows
// stream past it from L2. A comes from prepared panels (panels != nullptr: block-major,
// k-major inside, 12 rows per k) or is read where it is (see rows()).
struct RowRanges {
  Index m, k;
  const float* panels;
  const float* a;
  Index lda;
  bool ta;
  const PreparedB* b;
  float* c;
  Index ldc;
  Epilogue epilogue;
  Index blocks_per_part;

  void operator()(int part, int /*worker*/) const {
    const Index i_begin = static_cast<Index>(part) * blocks_per_part * kMr;
    const Index i_end = std::min(m, i_begin + blocks_per_part * kMr);
    for (Index i = i_begin; i < i_end; i += kMc) rows(i, std::min(i_end, i + kMc));
  }

  // rows [i_begin, i_end), at most kMc of them
  void rows(Index i_begin, Index i_end) const {
    // an A given as it is is read in place, full 12-row blocks at least; a last block of
    // fewer rows is packed (zero rows below it), as is every block of a one-row product
    // on the stack (12 KiB), so no thread has a buffer to grow on its first chunk
    float own[kMr * kKc];
    const Index tail = m == 1 ? 0 : m / kMr * kMr;
    for (Index k0 = 0; k0 < k; k0 += kKc) {
      const Index kc = std::min(kKc, k - k0);
      if (!panels && i_end > tail) {
        pack_a(a, lda, ta, tail, m - tail, k0, kc, own);
      }
      auto panel_of = [&](Index i0) {
        if (panels) return APanel{panels + i0 * k + k0 * kMr, kMr, false};
        if (i0 >= tail) return APanel{own, kMr, false};
        return ta ? APanel{a + k0 * lda + i0, lda, false} : APanel{a + i0 * lda + k0, lda, true};
      };
      // biases once, on the first k block; ReLU, the mask and the dot once, on the last,
      // where c may go unwritten (earlier blocks keep their partial sums in it)
      const bool first = k0 == 0, last = k0 + kc == k;
      const bool dot = last && epilogue.dot_out;
      auto store_of = [&](Index i0) {
        return Store{!first || epilogue.accumulate,
                     first && epilogue.row_bias ? epilogue.row_bias + i0 : nullptr,
                     first ? epilogue.col_bias : nullptr,
                     epilogue.relu && last,
                     last && epilogue.keep_positive ? epilogue.keep_positive + i0 * ldc : nullptr,
                     dot ? epilogue.dot_weights + i0 : nullptr,
                     dot ? epilogue.dot_out : nullptr,
                     !last || epilogue.store_c};
      };
      if (m == 1) {
        kernel_one_row(kc, panel_of(0).p, *b, k0, c, store_of(0));
        continue;
      }
      for (Index j = 0; j < b->n; j += kNr)
        for (Index i0 = i_begin; i0 < i_end; i0 += kMr)
          tile(kc, panel_of(i0), *b, k0, j, c + i0 * ldc, ldc, std::min(kMr, m - i0), store_of(i0));
    }
  }
};

// the first 64-byte aligned float at or after p
template <typename Float>
Float* align64(Float* p) {
  const auto address = reinterpret_cast<std::uintptr_t>(p);
  return reinterpret_cast<Float*>((address + 63) & ~std::uintptr_t(63));
}

void run_blocks(RowRanges& job, int threads) {
  if (job.m == 0 || job.b->n == 0) return;
  if (job.k == 0) {
    // no products: the epilogue alone
    if (!job.epilogue.accumulate)
      for (Index i = 0; i < job.m; ++i) std::fill_n(job.c + i * job.ldc, job.b->n, 0.0f);
    apply_epilogue(job.epilogue, 0, job.m, job.b->n, job.c, job.ldc);
    return;
  }
  // no more threads than the product has work for (handing a part to a worker costs about
  // a microsecond; a layer with 6 inputs or 1 output is done sooner on one thread)
  const double macs = static_cast<double>(job.m) * static_cast<double>(job.b->n) * static_cast<double>(job.k);
  threads = std::min(threads, std::max(1, static_cast<int>(macs / kMinMacsPerThread)));
  if (job.epilogue.dot_out) threads = 1;  // a dot takes the rows in order
  // a few parts per thread, so a thread that was descheduled holds the others up less
  const Index blocks = (job.m + kMr - 1) / kMr;
  const Index parts = threads <= 1 ? 1 : std::min<Index>(blocks, 4 * threads);
  job.blocks_per_part = (blocks + parts - 1) / parts;
  parallel_for(threads, static_cast<int>((blocks + job.blocks_per_part - 1) / job.blocks_per_part), job);
}

std::size_t prepared_a_floats(Index m, Index k) { return static_cast<std::size_t>(round_up(m, kMr) * k); }

// rows of a transposed B: whole vectors, and off a multiple of 64 floats, where the
// transposition's 16 stores of a tile 1 KiB apart would fall in a few L1 sets (256 x 256:
// 10.6 -> 6.7 us)
Index prepared_b_ld(Index n) {
  const Index ld = round_up(n, kLanes);
  return ld % 64 == 0 ? ld + kLanes : ld;
}

std::size_t prepared_b_floats(Index k, Index n, bool tb) {
  if (!tb || k == 0 || n == 0) return 0;
  return static_cast<std::size_t>(k * prepared_b_ld(n) + kLanes);
}

PreparedA prepared_a_in(const std::vector<float>& storage, Index m, Index k) { return {storage.data(), 0, m, k}; }

// panels at the very start of storage (not aligned: the kernel reads them a float at a
// time), so prepared_a_in finds them again in a copy
PreparedA prepare_a(Index m, Index k, const float* a, Index lda, bool ta, std::vector<float>& storage) {
  grow(storage, avx512::prepared_a_floats(m, k));
  for (Index i0 = 0; i0 < m; i0 += kMr)
    pack_a(a, lda, ta, i0, std::min(kMr, m - i0), 0, k, storage.data() + i0 * k);
  return avx512::prepared_a_in(storage, m, k);
}

PreparedB prepared_b_in(const std::vector<float>& storage, Index k, Index n, const float* b, Index ldb, bool tb) {
  if (!tb) return {b, ldb, false, k, n};
  return {align64(storage.data()), prepared_b_ld(n), false, k, n};
}

PreparedB prepare_b(Index k, Index n, const float* b, Index ldb, bool tb, std::vector<float>& storage, int threads) {
  if (!tb) return {b, ldb, false, k, n};
  // transpose b (n x k) into a k x n copy with 64-byte aligned rows, 16 x 16 tiles at a
  // time, a column of tiles per part
  const Index ld = prepared_b_ld(n);
  grow(storage, avx512::prepared_b_floats(k, n, tb));
  float* out = align64(storage.data());
  auto columns = [&](int part, int) {
    const Index j0 = static_cast<Index>(part) * kLanes;
    const Index jn = std::min(kLanes, n - j0);
    const __mmask16 j_mask = lanes_mask(jn);
    for (Index k0 = 0; k0 < k; k0 += kLanes) {
      const Index kn = std::min(kLanes, k - k0);
      const __mmask16 k_mask = lanes_mask(kn);
      __m512 r[16];
      if (jn == kLanes && kn == kLanes) {
        // a whole tile: constant indices throughout, so the tile never leaves the registers
        for (int j = 0; j < 16; ++j) r[j] = _mm512_loadu_ps(b + (j0 + j) * ldb + k0);
        transpose16(r);
        for (int kk = 0; kk < 16; ++kk) _mm512_storeu_ps(out + (k0 + kk) * ld + j0, r[kk]);
        continue;
      }
      for (Index j = 0; j < 16; ++j)
        r[j] = j < jn ? _mm512_maskz_loadu_ps(k_mask, b + (j0 + j) * ldb + k0) : _mm512_setzero_ps();
      transpose16(r);
      for (Index kk = 0; kk < kn; ++kk) _mm512_mask_storeu_ps(out + (k0 + kk) * ld + j0, j_mask, r[kk]);
    }
  };
  const double values = static_cast<double>(n) * static_cast<double>(k);
  parallel_for(values >= 32768 ? threads : 1, static_cast<int>((n + kLanes - 1) / kLanes), columns);
  return avx512::prepared_b_in(storage, k, n, b, ldb, tb);
}

void gemm_prepared(const PreparedA& a, const PreparedB& b, float* c, Index ldc, const Epilogue& epilogue,
                   int threads) {
  RowRanges job{a.m, b.k, a.data, nullptr, 0, false, &b, c, ldc, epilogue, 0};
  run_blocks(job, threads);
}

void gemm(Index m, const float* a, Index lda, bool ta, const PreparedB& b, float* c, Index ldc,
          const Epilogue& epilogue, int threads) {
  RowRanges job{m, b.k, nullptr, a, lda, ta, &b, c, ldc, epilogue, 0};
  run_blocks(job, threads);
}

}  // namespace
}  // namespace avx512

const GemmPath kAvx512Path{avx512::prepare_a,         avx512::prepared_a_in,     avx512::prepare_b,
                           avx512::prepared_b_in,     avx512::prepared_a_floats, avx512::prepared_b_floats,
                           avx512::gemm_prepared,     avx512::gemm};

}  // namespace xplore::nn::detail
