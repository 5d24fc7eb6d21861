// SPDX-License-Identifier: MIT
// What the GEMM paths share: buffer growth, the matrix-vector cases (Eigen's GEMV, compiled
// for baseline x86-64 like the rest of the library, so the same bits on every CPU), the
// dispatch of every call to the path of the instruction set in use, and gemm_add's choice
// between a matrix-vector product and the matrix-matrix kernel.
#include "gemm.h"

#include "eigen_core.h"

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

const GemmPath& gemm_path(Isa isa) {
  switch (isa) {
    case Isa::avx512:
      return kAvx512Path;
    case Isa::avx2:
      return kAvx2Path;
    case Isa::baseline:
      break;
  }
  return kBaselinePath;
}

const GemmPath& active_gemm_path() {
  static const GemmPath& path = gemm_path(active_isa());
  return path;
}

PreparedA prepare_a(Index m, Index k, const float* a, Index lda, bool ta, std::vector<float>& storage) {
  return active_gemm_path().prepare_a(m, k, a, lda, ta, storage);
}

PreparedA prepared_a_in(const std::vector<float>& storage, Index m, Index k) {
  return active_gemm_path().prepared_a_in(storage, m, k);
}

PreparedB prepare_b(Index k, Index n, const float* b, Index ldb, bool tb, std::vector<float>& storage,
                    int threads) {
  return active_gemm_path().prepare_b(k, n, b, ldb, tb, storage, threads);
}

PreparedB prepared_b_in(const std::vector<float>& storage, Index k, Index n, const float* b, Index ldb, bool tb) {
  return active_gemm_path().prepared_b_in(storage, k, n, b, ldb, tb);
}

std::size_t prepared_a_floats(Index m, Index k) { return active_gemm_path().prepared_a_floats(m, k); }

std::size_t prepared_b_floats(Index k, Index n, bool tb) { return active_gemm_path().prepared_b_floats(k, n, tb); }

std::size_t gemm_workspace(Index, Index n, Index k, bool tb) { return prepared_b_floats(k, n, tb); }

void gemm(const PreparedA& a, const PreparedB& b, float* c, Index ldc, const Epilogue& epilogue, int threads) {
  active_gemm_path().gemm_prepared(a, b, c, ldc, epilogue, threads);
}

void gemm(Index m, const float* a, Index lda, bool ta, const PreparedB& b, float* c, Index ldc,
          const Epilogue& epilogue, int threads) {
  active_gemm_path().gemm(m, a, lda, ta, b, c, ldc, epilogue, threads);
}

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
