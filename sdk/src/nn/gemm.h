// The SDK's one matrix-product path (internal to libxplore_sdk): row-major float GEMM
// through Eigen 3.4's own kernel with packing blocks in a caller-owned workspace, so a
// warm layer allocates nothing. Used by Mlp and Conv2d.
#pragma once

#include <cstddef>
#include <vector>

namespace xplore::nn::detail {

using Index = std::ptrdiff_t;  // Eigen::Index

// Grows a buffer to at least n values; never shrinks, so a warm buffer is never reallocated.
void grow(std::vector<float>& v, std::size_t n);

// c (m x n, leading dimension ldc) += op(a) * op(b), everything row-major; op(a) is m x k
// (a is stored k x m when ta), op(b) is k x n (b is stored n x k when tb). Matrix-vector
// shapes go to Eigen's GEMV; the rest to Eigen's GEMM kernel with blocks in `workspace`
// (grown when too small).
void gemm_add(Index m, Index n, Index k, const float* a, Index lda, bool ta, const float* b, Index ldb, bool tb,
              float* c, Index ldc, std::vector<float>& workspace);

// True when gemm_add takes a matrix-vector path for these arguments (no workspace).
bool is_gemv(Index m, Index n, bool ta, bool tb, Index lda, Index ldb, Index ldc);

// Floats of workspace gemm_add's GEMM path needs for an m x n x k product.
std::size_t gemm_workspace(Index m, Index n, Index k);

}  // namespace xplore::nn::detail
