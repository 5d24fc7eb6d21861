// Row-major GEMM on Eigen 3.4's internal kernel with owned packing blocks (see gemm.h).
#include "gemm.h"

// GCC 12 warns about _mm512_undefined_ps inside its own AVX-512 headers (a false positive),
// and Eigen 3.4 has unused variables when it is not included as a system header
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wunused-variable"
#include <Eigen/Core>
#pragma GCC diagnostic pop

#include <cstdint>
#include <type_traits>

namespace xplore::nn::detail {

static_assert(std::is_same_v<Index, Eigen::Index>, "gemm.h's Index must be Eigen's");

namespace {

using RowMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using ConstStridedMap = Eigen::Map<const RowMatrix, 0, Eigen::OuterStride<>>;
using VectorMap = Eigen::Map<Eigen::VectorXf>;
using ConstVectorMap = Eigen::Map<const Eigen::VectorXf>;

constexpr std::size_t kPad = EIGEN_DEFAULT_ALIGN_BYTES / sizeof(float);

// Eigen's own products heap-allocate their packing blocks on every call once the blocks
// pass EIGEN_STACK_ALLOCATION_LIMIT. This blocking hands Eigen's GEMM kernel blocks that
// live in a buffer the network owns, so a warm network allocates nothing. It drives
// Eigen 3.4's internal GEMM entry point (the one its products call); the build requires 3.4.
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
void run_gemm(Index rows, Index cols, Index depth, const float* lhs, Index lhs_stride,
              const float* rhs, Index rhs_stride, float* res, Index res_stride,
              OwnedBlocking& blocking) {
  using Product =
      Eigen::internal::general_matrix_matrix_product<Index, float, LhsOrder, false, float, RhsOrder,
                                                     false, Eigen::ColMajor, 1>;
  Product::run(rows, cols, depth, lhs, lhs_stride, rhs, rhs_stride, res, 1, res_stride, 1.0f,
               blocking, nullptr);
}

}  // namespace

void grow(std::vector<float>& v, std::size_t n) {
  if (v.size() < n) v.resize(n);
}

bool is_gemv(Index m, Index n, bool ta, bool tb, Index lda, Index ldb, Index ldc) {
  return (n == 1 && ldc == 1 && (tb || ldb == 1)) || (m == 1 && (!ta || lda == 1));
}

std::size_t gemm_workspace(Index m, Index n, Index k) {
  if (m == 0 || n == 0 || k == 0) return 0;
  Index kc = k, mc = n, nc = m;
  Eigen::internal::computeProductBlockingSizes<float, float, 1>(kc, mc, nc, Index(1));
  return static_cast<std::size_t>(kc * mc) + static_cast<std::size_t>(kc * nc) + 2 * kPad;
}

void gemm_add(Index m, Index n, Index k, const float* a, Index lda, bool ta, const float* b,
              Index ldb, bool tb, float* c, Index ldc, std::vector<float>& workspace) {
  if (m == 0 || n == 0 || k == 0) return;

  // one output column, contiguous: c = op(a) * b_vector
  if (n == 1 && ldc == 1 && (tb || ldb == 1)) {
    VectorMap cv(c, m);
    ConstVectorMap bv(b, k);
    if (ta)
      cv.noalias() += ConstStridedMap(a, k, m, Eigen::OuterStride<>(lda)).transpose() * bv;
    else
      cv.noalias() += ConstStridedMap(a, m, k, Eigen::OuterStride<>(lda)) * bv;
    return;
  }
  // one output row: c^T = op(b)^T * a_vector
  if (m == 1 && (!ta || lda == 1)) {
    VectorMap cv(c, n);
    ConstVectorMap av(a, k);
    if (tb)
      cv.noalias() += ConstStridedMap(b, n, k, Eigen::OuterStride<>(ldb)) * av;
    else
      cv.noalias() += ConstStridedMap(b, k, n, Eigen::OuterStride<>(ldb)).transpose() * av;
    return;
  }

  // a row-major c is a column-major c^T = op(b)^T * op(a)^T, which is what Eigen's kernel
  // computes: lhs op(b)^T is n x k, rhs op(a)^T is k x m
  Index kc = k, mc = n, nc = m;
  Eigen::internal::computeProductBlockingSizes<float, float, 1>(kc, mc, nc, Index(1));
  const std::size_t size_a = static_cast<std::size_t>(kc * mc);
  const std::size_t size_b = static_cast<std::size_t>(kc * nc);
  grow(workspace, size_a + size_b + 2 * kPad);
  float* block_a = align_up(workspace.data());
  float* block_b = align_up(block_a + size_a);
  OwnedBlocking blocking(mc, nc, kc, block_a, block_b);

  if (tb && ta)
    run_gemm<Eigen::RowMajor, Eigen::RowMajor>(n, m, k, b, ldb, a, lda, c, ldc, blocking);
  else if (tb)
    run_gemm<Eigen::RowMajor, Eigen::ColMajor>(n, m, k, b, ldb, a, lda, c, ldc, blocking);
  else if (ta)
    run_gemm<Eigen::ColMajor, Eigen::RowMajor>(n, m, k, b, ldb, a, lda, c, ldc, blocking);
  else
    run_gemm<Eigen::ColMajor, Eigen::ColMajor>(n, m, k, b, ldb, a, lda, c, ldc, blocking);
}

}  // namespace xplore::nn::detail
