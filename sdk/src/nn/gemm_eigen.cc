// SPDX-License-Identifier: MIT
// The baseline GEMM of gemm.h, for CPUs without AVX2 and FMA (or XPLORE_ISA=baseline):
// Eigen 3.4's own kernel, compiled for baseline x86-64 (SSE2 multiplies and adds, no FMA,
// so its sums are its own), with packing blocks in thread-local buffers so a warm product
// allocates nothing, and one blocking for all row slabs of a product, so splitting its rows
// among threads changes no sum.
#include "gemm.h"

#include "eigen_core.h"

#include <algorithm>
#include <cstdint>

#include "parallel.h"

namespace xplore::nn::detail {
namespace baseline {
namespace {

constexpr std::size_t kPad = EIGEN_DEFAULT_ALIGN_BYTES / sizeof(float);
constexpr Index kRowsPerPart = 64;

// Eigen's own products heap-allocate their packing blocks on every call once the blocks
// pass EIGEN_STACK_ALLOCATION_LIMIT. This blocking hands Eigen's GEMM kernel blocks that
// live in a buffer we own. It drives Eigen 3.4's internal GEMM entry point (the one its
// products call); the build requires 3.4.
class OwnedBlocking : public Eigen::internal::level3_blocking<float, float> {
 public:
  OwnedBlocking(Index mc, Index nc, Index kc, float* block_a, float* block_b) {
    this->m_mc = mc;
    this->m_nc = nc;
    this->m_kc = kc;
    this->m_blockA = block_a;
    this->m_blockB = block_b;
  }
};

float* align_up(float* p) {
  constexpr std::uintptr_t kAlign = EIGEN_DEFAULT_ALIGN_BYTES;
  const auto address = reinterpret_cast<std::uintptr_t>(p);
  return reinterpret_cast<float*>((address + kAlign - 1) & ~(kAlign - 1));
}

template <int LhsOrder, int RhsOrder>
void run_gemm(Index rows, Index cols, Index depth, const float* lhs, Index lhs_stride, const float* rhs,
              Index rhs_stride, float* res, Index res_stride, OwnedBlocking& blocking) {
  using Product = Eigen::internal::general_matrix_matrix_product<Index, float, LhsOrder, false, float, RhsOrder,
                                                                 false, Eigen::ColMajor, 1>;
  Product::run(rows, cols, depth, lhs, lhs_stride, rhs, rhs_stride, res, 1, res_stride, 1.0f, blocking, nullptr);
}

// Eigen's blocking for the whole product (rows of c are its nc), chosen as for a long k
// whatever k is, then k blocks no longer than k: Eigen's own choice for a short k can
// take bigger blocks than for a long one, and a warm product of a smaller batch (a
// convolution's weight gradient, whose k is rows x positions) would grow the buffers
void blocking_sizes(Index m, Index n, Index k, Index& kc, Index& mc, Index& nc) {
  constexpr Index kLongK = 1 << 14;
  kc = std::max(k, kLongK);
  mc = n;
  nc = m;
  Eigen::internal::computeProductBlockingSizes<float, float, 1>(kc, mc, nc, Index(1));
  kc = std::min(kc, k);
}

struct Slabs {
  Index m;
  const float* a;
  Index lda;
  bool ta;
  const PreparedB* b;
  float* c;
  Index ldc;
  Epilogue epilogue;
  Index kc, mc, nc;

  void operator()(int part, int /*worker*/) const {
    const Index i0 = static_cast<Index>(part) * kRowsPerPart;
    const Index rows = std::min(kRowsPerPart, m - i0);
    float* c_rows = c + i0 * ldc;
    if (!epilogue.accumulate)
      for (Index i = 0; i < rows; ++i) std::fill_n(c_rows + i * ldc, b->n, 0.0f);
    if (b->k > 0) product(i0, rows, c_rows);
    apply_epilogue(epilogue, i0, rows, b->n, c_rows, ldc);
  }

  void product(Index i0, Index rows, float* c_rows) const {
    static thread_local std::vector<float> blocks;
    const std::size_t size_a = static_cast<std::size_t>(kc * mc), size_b = static_cast<std::size_t>(kc * nc);
    grow(blocks, size_a + size_b + 2 * kPad);
    float* block_a = align_up(blocks.data());
    OwnedBlocking blocking(mc, nc, kc, block_a, align_up(block_a + size_a));
    // a row-major c is a column-major c^T = op(b)^T op(a)^T, what Eigen's kernel computes
    const float* a_rows = ta ? a + i0 : a + i0 * lda;
    const Index n = b->n, k = b->k;
    if (b->transposed && ta)
      run_gemm<Eigen::RowMajor, Eigen::RowMajor>(n, rows, k, b->data, b->ld, a_rows, lda, c_rows, ldc, blocking);
    else if (b->transposed)
      run_gemm<Eigen::RowMajor, Eigen::ColMajor>(n, rows, k, b->data, b->ld, a_rows, lda, c_rows, ldc, blocking);
    else if (ta)
      run_gemm<Eigen::ColMajor, Eigen::RowMajor>(n, rows, k, b->data, b->ld, a_rows, lda, c_rows, ldc, blocking);
    else
      run_gemm<Eigen::ColMajor, Eigen::ColMajor>(n, rows, k, b->data, b->ld, a_rows, lda, c_rows, ldc, blocking);
  }
};

std::size_t prepared_a_floats(Index m, Index k) { return static_cast<std::size_t>(m * k); }
std::size_t prepared_b_floats(Index, Index, bool) { return 0; }

PreparedA prepared_a_in(const std::vector<float>& storage, Index m, Index k) { return {storage.data(), k, m, k}; }

// a row-major copy of op(a), so the result lives in storage like the AVX-512 path's panels
PreparedA prepare_a(Index m, Index k, const float* a, Index lda, bool ta, std::vector<float>& storage) {
  grow(storage, baseline::prepared_a_floats(m, k));
  for (Index i = 0; i < m; ++i)
    for (Index kk = 0; kk < k; ++kk) storage[static_cast<std::size_t>(i * k + kk)] = ta ? a[kk * lda + i] : a[i * lda + kk];
  return baseline::prepared_a_in(storage, m, k);
}

PreparedB prepared_b_in(const std::vector<float>&, Index k, Index n, const float* b, Index ldb, bool tb) {
  return {b, ldb, tb, k, n};
}

PreparedB prepare_b(Index k, Index n, const float* b, Index ldb, bool tb, std::vector<float>& storage, int) {
  return baseline::prepared_b_in(storage, k, n, b, ldb, tb);
}

void gemm(Index m, const float* a, Index lda, bool ta, const PreparedB& b, float* c, Index ldc,
          const Epilogue& epilogue, int threads) {
  if (m == 0 || b.n == 0) return;
  Slabs job{m, a, lda, ta, &b, c, ldc, epilogue, 0, 0, 0};
  // the blocking of a whole 64-row slab whatever m is: the same k blocks (so the same sums)
  // for a row in a product of any size, and the same buffers, so a warm product of fewer
  // rows allocates nothing
  if (b.k > 0) blocking_sizes(kRowsPerPart, b.n, b.k, job.kc, job.mc, job.nc);
  // a dot takes the rows in order
  parallel_for(epilogue.dot_out ? 1 : threads, static_cast<int>((m + kRowsPerPart - 1) / kRowsPerPart), job);
}

void gemm_prepared(const PreparedA& a, const PreparedB& b, float* c, Index ldc, const Epilogue& epilogue,
                   int threads) {
  baseline::gemm(a.m, a.data, a.ld, false, b, c, ldc, epilogue, threads);
}

}  // namespace
}  // namespace baseline

const GemmPath kBaselinePath{baseline::prepare_a,         baseline::prepared_a_in,     baseline::prepare_b,
                             baseline::prepared_b_in,     baseline::prepared_a_floats, baseline::prepared_b_floats,
                             baseline::gemm_prepared,     baseline::gemm};

}  // namespace xplore::nn::detail
