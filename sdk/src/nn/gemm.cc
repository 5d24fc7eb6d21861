// What both GEMM paths share: buffer growth, the matrix-vector cases (Eigen's GEMV) and
// gemm_add's dispatch between them and the matrix-matrix kernel.
#include "gemm.h"

// GCC 12 warns about _mm512_undefined_ps inside its own AVX-512 headers (a false positive),
// and Eigen 3.4 has unused variables when it is not included as a system header
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wunused-variable"
#include <Eigen/Core>
#pragma GCC diagnostic pop

#include <cmath>
#include <type_traits>

namespace xplore::nn::detail {

static_assert(std::is_same_v<Index, Eigen::Index>, "gemm.h's Index must be Eigen's");

namespace {
using RowMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using ConstStridedMap = Eigen::Map<const RowMatrix, 0, Eigen::OuterStride<>>;
using VectorMap = Eigen::Map<Eigen::VectorXf>;
using ConstVectorMap = Eigen::Map<const Eigen::VectorXf>;

// c (m, contiguous) += op(a) * b (k, contiguous)
void gemv_add(Index m, Index k, const float* a, Index lda, bool ta, const float* b, float* c) {
  VectorMap cv(c, m);
  ConstVectorMap bv(b, k);
  if (ta)
    cv.noalias() += ConstStridedMap(a, k, m, Eigen::OuterStride<>(lda)).transpose() * bv;
  else
    cv.noalias() += ConstStridedMap(a, m, k, Eigen::OuterStride<>(lda)) * bv;
}
}  // namespace

void grow(std::vector<float>& v, std::size_t n) {
  if (v.size() < n) v.resize(n);
}

bool is_gemv(Index m, Index n, bool ta, bool tb, Index lda, Index ldb, Index ldc) {
  return (n == 1 && ldc == 1 && (tb || ldb == 1)) || (m == 1 && (!ta || lda == 1));
}

void apply_epilogue(const Epilogue& e, Index i0, Index rows, Index n, float* c_rows, Index ldc) {
  if (!e.row_bias && !e.col_bias && !e.relu && !e.keep_positive && !e.dot_out) return;
  for (Index i = 0; i < rows; ++i)
    for (Index j = 0; j < n; ++j) {
      float x = c_rows[i * ldc + j];
      if (e.row_bias) x += e.row_bias[i0 + i];
      if (e.col_bias) x += e.col_bias[j];
      if (e.relu) x = x > 0.0f ? x : 0.0f;
      if (e.keep_positive && !(e.keep_positive[(i0 + i) * ldc + j] > 0.0f)) x = 0.0f;
      c_rows[i * ldc + j] = x;
      if (e.dot_out) e.dot_out[j] = std::fma(e.dot_weights[i0 + i], x, e.dot_out[j]);
    }
}

void gemm_add(Index m, Index n, Index k, const float* a, Index lda, bool ta, const float* b, Index ldb, bool tb,
              float* c, Index ldc, std::vector<float>& workspace, int threads) {
  if (m == 0 || n == 0 || k == 0) return;
  // one output column, contiguous: c = op(a) * b_vector
  if (n == 1 && ldc == 1 && (tb || ldb == 1)) return gemv_add(m, k, a, lda, ta, b, c);
  // one output row: c^T = op(b)^T * a_vector, op(b)^T is b itself when tb
  if (m == 1 && (!ta || lda == 1)) return gemv_add(n, k, b, ldb, !tb, a, c);
  const PreparedB prepared = prepare_b(k, n, b, ldb, tb, workspace, threads);
  gemm(m, a, lda, ta, prepared, c, ldc, Epilogue{}, threads);
}

}  // namespace xplore::nn::detail
