// SPDX-License-Identifier: MIT
// The AVX2 + FMA GEMM of gemm.h: a 6 x 16 register-blocked kernel (12 accumulators, two B
// vectors and a broadcast: 15 of the 16 registers) over A read in place (or from panels
// packed 6 rows at a time) and row-major B (its 16-column panels packed where they serve
// enough rows), in k blocks of 256. It keeps the loop order of gemm_avx512.cc with
// half-width vectors: every output value is the same chain of fused multiply-adds, each k
// block's sum is added to c in the same order and the epilogue takes the same steps, so
// the two paths give the same bits. Compiled for AVX2 and FMA by the
// target pragma below, which covers this file's own functions only (see gemm_avx512.cc).
#include <immintrin.h>

#include <algorithm>
#include <cstdint>
#include <vector>

#include "gemm.h"
#include "parallel.h"

#pragma GCC target("avx2,fma")

namespace xplore::nn::detail {
namespace avx2 {
namespace {

constexpr Index kMr = 6;                       // rows of c per kernel call (and per packed panel)
constexpr Index kLanes = 8;                    // floats per vector
constexpr Index kNr = 2 * kLanes;              // columns of c per kernel call: two vectors
constexpr Index kKc = 256;                     // k per pass, as gemm_avx512.cc's (the same sums)
constexpr Index kMc = 40 * kMr;                // rows per pass over B's panels: their packed A (240 KiB) stays in L2
constexpr Index kMinRowsToPackB = 4 * kMr;      // row blocks a packed panel of B must serve to pay for itself
constexpr Index kPackBFromBytes = 16 * 1024;   // a panel of B spanning less stays in L1 unpacked
constexpr double kMinMacsPerThread = 1 << 20;  // a thread's least work: about 10 us

Index round_up(Index x, Index to) { return (x + to - 1) / to * to; }

// the first 32-byte aligned float at or after p
template <typename Float>
Float* align32(Float* p) {
  const auto address = reinterpret_cast<std::uintptr_t>(p);
  return reinterpret_cast<Float*>((address + 31) & ~std::uintptr_t(31));
}

// lanes [0, n) of a vector, for masked loads and stores (n clipped to [0, 8])
__m256i lanes_mask(Index n) {
  const Index live = std::min(kLanes, std::max<Index>(0, n));
  return _mm256_cmpgt_epi32(_mm256_set1_epi32(static_cast<int>(live)), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
}

// r[0..8) = the 8 x 8 tile whose row i is r[i], transposed in registers
[[gnu::always_inline]] inline void transpose8(__m256 r[8]) {
  __m256 t[8], u[8];
  for (int i = 0; i < 8; i += 2) {
    t[i] = _mm256_unpacklo_ps(r[i], r[i + 1]);
    t[i + 1] = _mm256_unpackhi_ps(r[i], r[i + 1]);
  }
  for (int i = 0; i < 8; i += 4) {
    u[i] = _mm256_shuffle_ps(t[i], t[i + 2], 0x44);
    u[i + 1] = _mm256_shuffle_ps(t[i], t[i + 2], 0xee);
    u[i + 2] = _mm256_shuffle_ps(t[i + 1], t[i + 3], 0x44);
    u[i + 3] = _mm256_shuffle_ps(t[i + 1], t[i + 3], 0xee);
  }
  for (int i = 0; i < 4; ++i) {
    r[i] = _mm256_permute2f128_ps(u[i], u[i + 4], 0x20);
    r[i + 4] = _mm256_permute2f128_ps(u[i], u[i + 4], 0x31);
  }
}

// rows [i0, i0 + rows) and k [k0, k0 + kc) of op(a) into panel[kk * kMr + r], rows past
// `rows` zero
void pack_a(const float* a, Index lda, bool ta, Index i0, Index rows, Index k0, Index kc, float* panel) {
  for (Index kk = 0; kk < kc; ++kk)
    for (Index r = 0; r < kMr; ++r)
      panel[kk * kMr + r] = r >= rows ? 0.0f : ta ? a[(k0 + kk) * lda + i0 + r] : a[(i0 + r) * lda + k0 + kk];
}

// What one kernel call does with its sums (gemm_avx512.cc's Store): row_bias is at the
// call's first row, col_bias at its first column
struct Store {
  bool load_c;
  const float* row_bias;
  const float* col_bias;
  bool relu;
  const float* keep;   // at the call's first row and column, rows ldc apart
  const float* dot_w;  // at the call's first row (Epilogue::dot_weights)
  float* dot;          // at the call's first column (Epilogue::dot_out)
  bool store_c;
};

Store at_column(Store s, Index j) {
  if (s.col_bias) s.col_bias += j;
  if (s.keep) s.keep += j;
  if (s.dot) s.dot += j;
  return s;
}

// Where a kernel call reads its MR rows of op(A) for a k block: element (r, kk) at
// p[kk * step + r] (k-major: a packed panel, or a transposed A read in place) or at
// p[r * step + kk] (row-major: an A read in place, full 6-row blocks only)
struct APanel {
  const float* p;
  Index step;
  bool row_major;
};

// The epilogue of a kernel call on its sums acc[v][r] (rows [0, live) of c), in the steps
// and order of gemm_avx512.cc's finish: [+ c] [+ row bias] [+ column bias] [ReLU] [keep
// mask] [into the dot, rows in order], then the store.
template <int MR, int NV, bool kFull, bool kAllRows>
[[gnu::always_inline]] inline void finish(__m256 (&acc)[NV][MR], float* c, Index ldc, int live, const __m256i* m,
                                          const Store& store) {
  auto load = [&](const float* p, int v) {
    return kFull ? _mm256_loadu_ps(p + v * kLanes) : _mm256_maskload_ps(p + v * kLanes, m[v]);
  };
  auto each = [&](auto&& step) {
#pragma GCC unroll 6
    for (int r = 0; r < MR; ++r)
      if (kAllRows || r < live)
        for (int v = 0; v < NV; ++v) step(r, v);
  };
  const __m256 zero = _mm256_setzero_ps();
  if (store.load_c) each([&](int r, int v) { acc[v][r] = _mm256_add_ps(acc[v][r], load(c + r * ldc, v)); });
  if (store.row_bias)
    each([&](int r, int v) { acc[v][r] = _mm256_add_ps(acc[v][r], _mm256_set1_ps(store.row_bias[r])); });
  if (store.col_bias) {
    __m256 cb[NV];
    for (int v = 0; v < NV; ++v) cb[v] = load(store.col_bias, v);
    each([&](int r, int v) { acc[v][r] = _mm256_add_ps(acc[v][r], cb[v]); });
  }
  if (store.relu) each([&](int r, int v) { acc[v][r] = _mm256_max_ps(acc[v][r], zero); });
  if (store.keep)
    each([&](int r, int v) {
      const __m256 positive = _mm256_cmp_ps(load(store.keep + r * ldc, v), zero, _CMP_GT_OQ);
      acc[v][r] = _mm256_and_ps(positive, acc[v][r]);
    });
  if (store.dot) {
    __m256 dot[NV];
    for (int v = 0; v < NV; ++v) dot[v] = load(store.dot, v);
    each([&](int r, int v) { dot[v] = _mm256_fmadd_ps(_mm256_set1_ps(store.dot_w[r]), acc[v][r], dot[v]); });
    for (int v = 0; v < NV; ++v) {
      if (kFull) _mm256_storeu_ps(store.dot + v * kLanes, dot[v]);
      else _mm256_maskstore_ps(store.dot + v * kLanes, m[v], dot[v]);
    }
  }
  if (!store.store_c) return;
  each([&](int r, int v) {
    if (kFull) _mm256_storeu_ps(c + r * ldc + v * kLanes, acc[v][r]);
    else _mm256_maskstore_ps(c + r * ldc + v * kLanes, m[v], acc[v][r]);
  });
}

// c[0..MR) x [0..8 NV) = [c +] op(A) rows (MR x kc) * b (kc x 8 NV at stride ldb), then the
// epilogue (finish); only `rows` rows of c are written; kFull: all 8 NV columns are there
// (else masks m[0..NV) say which)
template <int MR, int NV, bool kFull, bool kRowMajor>
void kernel(Index kc, const float* a, Index a_step, const float* b, Index ldb, const __m256i* m, float* c,
            Index ldc, Index rows, const Store& store) {
  auto load = [&](const float* p, int v) {
    return kFull ? _mm256_loadu_ps(p + v * kLanes) : _mm256_maskload_ps(p + v * kLanes, m[v]);
  };
  __m256 acc[NV][MR];
#pragma GCC unroll 6
  for (int r = 0; r < MR; ++r)
    for (int v = 0; v < NV; ++v) acc[v][r] = _mm256_setzero_ps();
  const float* row[MR];
  for (int r = 0; r < MR; ++r) row[r] = a + (kRowMajor ? r * a_step : 0);
#pragma GCC unroll 2
  for (Index kk = 0; kk < kc; ++kk) {
    __m256 bv[NV];
    for (int v = 0; v < NV; ++v) bv[v] = load(b, v);
#pragma GCC unroll 6
    for (int r = 0; r < MR; ++r) {
      const __m256 x = _mm256_broadcast_ss(kRowMajor ? row[r] + kk : a + r);
      for (int v = 0; v < NV; ++v) acc[v][r] = _mm256_fmadd_ps(x, bv[v], acc[v][r]);
    }
    b += ldb;
    if (!kRowMajor) a += a_step;
  }
  if (rows >= MR) finish<MR, NV, kFull, true>(acc, c, ldc, MR, m, store);
  else finish<MR, NV, kFull, false>(acc, c, ldc, static_cast<int>(rows), m, store);
}

// One row of c (a layer with one output, as c^T): 64 columns at a time, eight independent
// sums to hide the FMA latency; the same sums and epilogue as kernel<MR>
void kernel_one_row(Index kc, const float* panel, const PreparedB& b, Index k0, float* c, const Store& store) {
  constexpr int kVectors = 8;
  const float* b_rows = b.data + k0 * b.ld;
  for (Index j = 0; j < b.n; j += kVectors * kLanes) {
    __m256i mask[kVectors];
    for (int v = 0; v < kVectors; ++v) mask[v] = lanes_mask(b.n - j - v * kLanes);
    __m256 acc[kVectors][1];
    for (int v = 0; v < kVectors; ++v) acc[v][0] = _mm256_setzero_ps();
    const float* bk = b_rows + j;
    for (Index kk = 0; kk < kc; ++kk, bk += b.ld) {
      const __m256 x = _mm256_broadcast_ss(panel + kk * kMr);
#pragma GCC unroll 8
      for (int v = 0; v < kVectors; ++v)
        acc[v][0] = _mm256_fmadd_ps(x, _mm256_maskload_ps(bk + v * kLanes, mask[v]), acc[v][0]);
    }
    finish<1, kVectors, false, true>(acc, c + j, 0, 1, mask, at_column(store, j));
  }
}

// One block of up to 6 rows by one 16-column panel, with the smallest kernel that covers
// the rows (6, 4 or 2) and the columns (16 or 8)
template <int NV, bool kFull>
void tile_rows(Index kc, const APanel& a, const float* bj, Index ldb, const __m256i* m, float* c, Index ldc,
               Index rows, const Store& store) {
  if (a.row_major) kernel<6, NV, kFull, true>(kc, a.p, a.step, bj, ldb, m, c, ldc, rows, store);
  else if (rows > 4) kernel<6, NV, kFull, false>(kc, a.p, a.step, bj, ldb, m, c, ldc, rows, store);
  else if (rows > 2) kernel<4, NV, kFull, false>(kc, a.p, a.step, bj, ldb, m, c, ldc, rows, store);
  else kernel<2, NV, kFull, false>(kc, a.p, a.step, bj, ldb, m, c, ldc, rows, store);
}

// Where a k block's kernel calls read A: whole 6-row block i0 at base + i0 * per_row; a
// last block of fewer rows at `own` (A read in place: that block packed), or at base as
// well (packed panels, zero rows below A's)
struct ASource {
  const float* base;
  Index per_row;
  Index step;
  bool row_major;
  const float* own;

  APanel last_block(Index i0) const {
    if (own) return {own, kMr, false};
    return {base + i0 * per_row, step, row_major};
  }
};

// the Store of the kernel call at row i0, from the one at row 0
Store at_row(Store s, Index i0, Index ldc) {
  if (s.row_bias) s.row_bias += i0;
  if (s.keep) s.keep += i0 * ldc;
  if (s.dot_w) s.dot_w += i0;
  return s;
}

// Rows [i_begin, i_end) of c, 6-row blocks in order, through B's 16-column panel bj (c and
// store at the panel's first column): whole blocks in one loop with the kernel fixed, then
// the last block of fewer rows with the smallest kernel that covers it. What a block does
// is what it did one call at a time; the loop only keeps the set-up per panel.
template <int NV, bool kFull>
void row_blocks(Index kc, const ASource& a, Index i_begin, Index i_end, Index m, const float* bj, Index ldb,
                const __m256i* mask, float* c, Index ldc, const Store& store) {
  Index i0 = i_begin;
  const Index whole_end = std::min(i_end, m / kMr * kMr);
  if (a.row_major) {
    for (; i0 < whole_end; i0 += kMr)
      kernel<6, NV, kFull, true>(kc, a.base + i0 * a.per_row, a.step, bj, ldb, mask, c + i0 * ldc, ldc, kMr,
                                 at_row(store, i0, ldc));
  } else {
    for (; i0 < whole_end; i0 += kMr)
      kernel<6, NV, kFull, false>(kc, a.base + i0 * a.per_row, a.step, bj, ldb, mask, c + i0 * ldc, ldc, kMr,
                                  at_row(store, i0, ldc));
  }
  if (i0 < i_end)  // the last block of A, fewer rows
    tile_rows<NV, kFull>(kc, a.last_block(i0), bj, ldb, mask, c + i0 * ldc, ldc, m - i0, at_row(store, i0, ldc));
}

// rows [i_begin, i_end) of c's columns [j, j + 16) (fewer at the right edge) from B's
// panel bj (rows ldb apart), with the kernel for the columns there
void panel_rows(Index kc, const ASource& a, Index i_begin, Index i_end, Index m, const float* bj, Index ldb,
                Index n, Index j, float* c, Index ldc, const Store& store_at_0) {
  const Store store = at_column(store_at_0, j);
  const Index left = n - j;
  const __m256i mask[2] = {lanes_mask(left), lanes_mask(left - kLanes)};
  if (left >= kNr) row_blocks<2, true>(kc, a, i_begin, i_end, m, bj, ldb, mask, c + j, ldc, store);
  else if (left > kLanes) row_blocks<2, false>(kc, a, i_begin, i_end, m, bj, ldb, mask, c + j, ldc, store);
  else if (left == kLanes) row_blocks<1, true>(kc, a, i_begin, i_end, m, bj, ldb, mask, c + j, ldc, store);
  else row_blocks<1, false>(kc, a, i_begin, i_end, m, bj, ldb, mask, c + j, ldc, store);
}

// kc rows of B's 16-column panel at bj (rows ldb apart, `cols` of them there) into
// contiguous rows of 16 (zeros past `cols`). B read in place has rows a multiple of 1 KiB
// apart in the MLP's backward pass (256 x 256 weights), and then its panel's rows share a
// few L1 sets and miss on every pass of a row block; a packed panel (16 KiB at kc 256) stays
// in L1 for every row block of the range.
void pack_b(const float* bj, Index ldb, Index kc, Index cols, float* panel) {
  if (cols == kNr) {  // a whole panel: plain loads (a masked load is slower on AMD's cores)
    for (Index kk = 0; kk < kc; ++kk)
      for (int v = 0; v < 2; ++v) _mm256_store_ps(panel + kk * kNr + v * kLanes, _mm256_loadu_ps(bj + kk * ldb + v * kLanes));
    return;
  }
  const __m256i m[2] = {lanes_mask(cols), lanes_mask(cols - kLanes)};
  for (Index kk = 0; kk < kc; ++kk)
    for (int v = 0; v < 2; ++v)
      _mm256_store_ps(panel + kk * kNr + v * kLanes, _mm256_maskload_ps(bj + kk * ldb + v * kLanes, m[v]));
}

// Rows [i_begin, i_end) of c, every column, every k block, in 6-row blocks, kMc rows at a
// time; for each k block and 16-column panel of B every block of those rows goes through
// before the next panel (gemm_avx512.cc's RowRanges)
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

  void rows(Index i_begin, Index i_end) const {
    // an A given as it is is read in place, full 6-row blocks at least; a last block of
    // fewer rows is packed (zero rows below it), as is every block of a one-row product
    // both on the stack (6 + 16 KiB), so no thread has a buffer to grow on its first chunk
    float own[kMr * kKc];                 // the last block of A's rows, packed
    alignas(32) float packed[kKc * kNr];  // B's panel, packed
    const Index whole = m / kMr * kMr;  // rows of whole 6-row blocks
    for (Index k0 = 0; k0 < k; k0 += kKc) {
      const Index kc = std::min(kKc, k - k0);
      if (!panels && i_end > whole) pack_a(a, lda, ta, whole, m - whole, k0, kc, own);
      const ASource source = panels ? ASource{panels + k0 * kMr, k, kMr, false, nullptr}
                             : ta   ? ASource{a + k0 * lda, 1, lda, false, own}
                                    : ASource{a + k0, lda, lda, true, own};
      const bool first = k0 == 0, last = k0 + kc == k;
      const bool dot = last && epilogue.dot_out;
      const Store store{!first || epilogue.accumulate,
                        first ? epilogue.row_bias : nullptr,
                        first ? epilogue.col_bias : nullptr,
                        epilogue.relu && last,
                        last ? epilogue.keep_positive : nullptr,
                        dot ? epilogue.dot_weights : nullptr,
                        dot ? epilogue.dot_out : nullptr,
                        !last || epilogue.store_c};
      if (m == 1) {
        kernel_one_row(kc, source.last_block(0).p, *b, k0, c, store);  // one row: the last block
        continue;
      }
      // a panel of B goes through every row block of the range: packed first where there
      // are enough blocks to pay for the copy and the panel's kc rows lie far enough
      // apart to contend for L1's sets; a panel spanning less (a 32-unit layer's 4 KiB)
      // stays in L1 as it is, and copying it again for every 240 rows took a tenth of a
      // small network's update (perf record of the quickstart's QXplore)
      const bool pack = i_end - i_begin >= kMinRowsToPackB && kc * b->ld * Index{sizeof(float)} > kPackBFromBytes;
      for (Index j = 0; j < b->n; j += kNr) {
        const float* bj = b->data + k0 * b->ld + j;
        Index ldb = b->ld;
        if (pack) {
          pack_b(bj, ldb, kc, std::min(kNr, b->n - j), packed);
          bj = packed;
          ldb = kNr;
        }
        panel_rows(kc, source, i_begin, i_end, m, bj, ldb, b->n, j, c, ldc, store);
      }
    }
  }
};

void run_blocks(RowRanges& job, int threads) {
  if (job.m == 0 || job.b->n == 0) return;
  if (job.k == 0) {
    if (!job.epilogue.accumulate)
      for (Index i = 0; i < job.m; ++i) std::fill_n(job.c + i * job.ldc, job.b->n, 0.0f);
    apply_epilogue(job.epilogue, 0, job.m, job.b->n, job.c, job.ldc);
    return;
  }
  const double macs = static_cast<double>(job.m) * static_cast<double>(job.b->n) * static_cast<double>(job.k);
  threads = std::min(threads, std::max(1, static_cast<int>(macs / kMinMacsPerThread)));
  if (job.epilogue.dot_out) threads = 1;  // a dot takes the rows in order
  // parts of at most kMc rows, as many for every thread: a part packs each panel of B
  // once for all its rows, so more parts than that would pack B more often for nothing
  // (at 4 parts a thread, 256 rows at 2 threads packed B 8 times and ran slower than 1)
  const Index blocks = (job.m + kMr - 1) / kMr;
  const Index blocks_per_pass = kMc / kMr;
  const Index parts =
      threads <= 1 ? 1 : std::min<Index>(blocks, threads * ((blocks + threads * blocks_per_pass - 1) / (threads * blocks_per_pass)));
  job.blocks_per_part = (blocks + parts - 1) / parts;
  parallel_for(threads, static_cast<int>((blocks + job.blocks_per_part - 1) / job.blocks_per_part), job);
}

std::size_t prepared_a_floats(Index m, Index k) { return static_cast<std::size_t>(round_up(m, kMr) * k); }

// rows of a transposed B: whole vectors, and off a multiple of 64 floats (as gemm_avx512.cc)
Index prepared_b_ld(Index n) {
  const Index ld = round_up(n, kLanes);
  return ld % 64 == 0 ? ld + kLanes : ld;
}

std::size_t prepared_b_floats(Index k, Index n, bool tb) {
  if (!tb || k == 0 || n == 0) return 0;
  return static_cast<std::size_t>(k * prepared_b_ld(n) + kLanes);
}

PreparedA prepared_a_in(const std::vector<float>& storage, Index m, Index k) { return {storage.data(), 0, m, k}; }

PreparedA prepare_a(Index m, Index k, const float* a, Index lda, bool ta, std::vector<float>& storage) {
  grow(storage, avx2::prepared_a_floats(m, k));
  for (Index i0 = 0; i0 < m; i0 += kMr)
    pack_a(a, lda, ta, i0, std::min(kMr, m - i0), 0, k, storage.data() + i0 * k);
  return avx2::prepared_a_in(storage, m, k);
}

PreparedB prepared_b_in(const std::vector<float>& storage, Index k, Index n, const float* b, Index ldb, bool tb) {
  if (!tb) return {b, ldb, false, k, n};
  return {align32(storage.data()), prepared_b_ld(n), false, k, n};
}

PreparedB prepare_b(Index k, Index n, const float* b, Index ldb, bool tb, std::vector<float>& storage, int threads) {
  if (!tb) return {b, ldb, false, k, n};
  // transpose b (n x k) into a k x n copy with 32-byte aligned rows, 8 x 8 tiles at a time,
  // a column of tiles per part; a row's padding (ld >= n rounded up to 8) takes the stores
  // of a last, partial column of tiles
  const Index ld = prepared_b_ld(n);
  grow(storage, avx2::prepared_b_floats(k, n, tb));
  float* out = align32(storage.data());
  auto columns = [&](int part, int) {
    const Index j0 = static_cast<Index>(part) * kLanes;
    const Index jn = std::min(kLanes, n - j0);
    for (Index k0 = 0; k0 < k; k0 += kLanes) {
      const Index kn = std::min(kLanes, k - k0);
      __m256 r[8];
      if (jn == kLanes && kn == kLanes) {
        for (int j = 0; j < 8; ++j) r[j] = _mm256_loadu_ps(b + (j0 + j) * ldb + k0);
      } else {
        const __m256i k_mask = lanes_mask(kn);
        for (Index j = 0; j < 8; ++j)
          r[j] = j < jn ? _mm256_maskload_ps(b + (j0 + j) * ldb + k0, k_mask) : _mm256_setzero_ps();
      }
      transpose8(r);
      for (Index kk = 0; kk < kn; ++kk) _mm256_store_ps(out + (k0 + kk) * ld + j0, r[kk]);
    }
  };
  const double values = static_cast<double>(n) * static_cast<double>(k);
  parallel_for(values >= 32768 ? threads : 1, static_cast<int>((n + kLanes - 1) / kLanes), columns);
  return avx2::prepared_b_in(storage, k, n, b, ldb, tb);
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
}  // namespace avx2

const GemmPath kAvx2Path{avx2::prepare_a,     avx2::prepared_a_in,     avx2::prepare_b,
                         avx2::prepared_b_in, avx2::prepared_a_floats, avx2::prepared_b_floats,
                         avx2::gemm_prepared, avx2::gemm};

}  // namespace xplore::nn::detail
