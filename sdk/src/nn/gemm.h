// SPDX-License-Identifier: MIT
// The SDK's one matrix-product path (internal to libxplore_sdk): row-major float GEMM,
// in three implementations of one contract, picked once per process by the instruction
// set in use (xplore/nn/isa.h): a register-blocked kernel of our own for AVX-512
// (gemm_avx512.cc: 12 rows by 32 columns) and for AVX2 with FMA (gemm_avx2.cc: 6 rows by
// 16 columns), each over A read in place (or packed once in row panels for many products)
// and B read in place or transposed once into a caller-owned buffer; and Eigen 3.4's
// kernel for baseline x86-64 (gemm_eigen.cc). In both kernels of our own every output value
// is one chain of fused multiply-adds in k order per k block of 256, the blocks' sums added
// to c in order and the epilogue applied in one order, so the two give the same bits, and a
// product's result does not depend on the thread count or on how its rows are split. A
// warm caller allocates nothing. Used by Mlp and Conv2d.
#pragma once

#include <cstddef>
#include <vector>

#include "xplore/nn/isa.h"

namespace xplore::nn::detail {

using Index = std::ptrdiff_t;  // Eigen::Index

// Grows a buffer to at least n values; never shrinks, so a warm buffer is never reallocated.
void grow(std::vector<float>& v, std::size_t n);

// op(A) (m x k) made ready for products with any number of B's, in a caller-owned buffer:
// packed row panels (12 rows with AVX-512, 6 with AVX2), or a row-major copy (Eigen:
// element (i, kk) at data[i * ld + kk]).
struct PreparedA {
  const float* data = nullptr;
  Index ld = 0;
  Index m = 0, k = 0;
};

// op(B) (k x n) made ready for products with any number of A's: element (kk, j) at
// data[kk * ld + j], or data[j * ld + kk] when transposed (only the Eigen path keeps a
// transposed B; the kernels of our own transpose it into the storage).
struct PreparedB {
  const float* data = nullptr;
  Index ld = 0;
  bool transposed = false;
  Index k = 0, n = 0;
};

// op(a) is m x k (a is stored k x m when ta); the result lives at the start of `storage`.
PreparedA prepare_a(Index m, Index k, const float* a, Index lda, bool ta, std::vector<float>& storage);
// The m x k PreparedA that prepare_a left in `storage`, found again (after `storage` was
// copied with its owner, say).
PreparedA prepared_a_in(const std::vector<float>& storage, Index m, Index k);
// op(b) is k x n (b is stored n x k when tb); `storage` holds the copy when one is made,
// by up to `threads` threads.
PreparedB prepare_b(Index k, Index n, const float* b, Index ldb, bool tb, std::vector<float>& storage,
                    int threads = 1);
// The PreparedB that prepare_b(k, n, b, ldb, tb, storage) made, found again (by a caller
// that keeps only the storage between calls).
PreparedB prepared_b_in(const std::vector<float>& storage, Index k, Index n, const float* b, Index ldb, bool tb);

// Floats of storage prepare_a / prepare_b need (prepare_b: 0 when it keeps a view).
std::size_t prepared_a_floats(Index m, Index k);
std::size_t prepared_b_floats(Index k, Index n, bool tb);

// What happens to c: c = [c +] op(a) op(b) [+ row_bias[i]] [+ col_bias[j]], then ReLU when
// asked, then zero wherever keep_positive (laid out like c, same ldc) is not > 0 (ReLU's
// derivative in a backward pass). Without accumulate, c's old values are never read.
//
// With dot_out, the final c also feeds a one-output layer on top of it, c^T's rows being
// that layer's inputs: dot_out[j] = fma(dot_weights[i], c(i, j), dot_out[j]) for i = 0, 1,
// ... in order (one chain per column over all m rows: with the kernels of our own the
// same sums as a separate 1 x m product for m <= 256, its one k block), so the next layer never reads c
// back. Such a product runs on one thread. Without store_c, c's final values may be left
// unwritten (the caller wants only the dot).
struct Epilogue {
  bool accumulate = true;
  const float* row_bias = nullptr;  // m values
  const float* col_bias = nullptr;  // n values
  bool relu = false;
  const float* keep_positive = nullptr;
  const float* dot_weights = nullptr;  // m values
  float* dot_out = nullptr;            // n values, added to
  bool store_c = true;
};

// c (m x n, leading dimension ldc) per the epilogue, everything row-major. Row blocks of c
// are shared among up to `threads` threads.
void gemm(const PreparedA& a, const PreparedB& b, float* c, Index ldc, const Epilogue& epilogue, int threads = 1);

// The same with A given as it is: each 12-row panel is packed by the thread that uses it.
void gemm(Index m, const float* a, Index lda, bool ta, const PreparedB& b, float* c, Index ldc,
          const Epilogue& epilogue, int threads = 1);

// c += op(a) * op(b) in one call: prepare_b into `workspace` (grown when too small), then
// gemm. Matrix-vector shapes take a matrix-vector path.
void gemm_add(Index m, Index n, Index k, const float* a, Index lda, bool ta, const float* b, Index ldb, bool tb,
              float* c, Index ldc, std::vector<float>& workspace, int threads = 1);

// Floats of workspace gemm_add needs for an m x n x k product with these transposes.
std::size_t gemm_workspace(Index m, Index n, Index k, bool tb = true);

// True when gemm_add takes a matrix-vector path for these arguments (no workspace).
bool is_gemv(Index m, Index n, bool ta, bool tb, Index lda, Index ldb, Index ldc);

// One implementation of the functions above: gemm.cc forwards each call to the path of
// the instruction set in use. A buffer prepared by one path is read by the same path only
// (the choice is made once per process).
struct GemmPath {
  PreparedA (*prepare_a)(Index m, Index k, const float* a, Index lda, bool ta, std::vector<float>& storage);
  PreparedA (*prepared_a_in)(const std::vector<float>& storage, Index m, Index k);
  PreparedB (*prepare_b)(Index k, Index n, const float* b, Index ldb, bool tb, std::vector<float>& storage,
                         int threads);
  PreparedB (*prepared_b_in)(const std::vector<float>& storage, Index k, Index n, const float* b, Index ldb,
                             bool tb);
  std::size_t (*prepared_a_floats)(Index m, Index k);
  std::size_t (*prepared_b_floats)(Index k, Index n, bool tb);
  void (*gemm_prepared)(const PreparedA& a, const PreparedB& b, float* c, Index ldc, const Epilogue& epilogue,
                        int threads);
  void (*gemm)(Index m, const float* a, Index lda, bool ta, const PreparedB& b, float* c, Index ldc,
               const Epilogue& epilogue, int threads);
};

extern const GemmPath kAvx512Path;    // gemm_avx512.cc
extern const GemmPath kAvx2Path;      // gemm_avx2.cc
extern const GemmPath kBaselinePath;  // gemm_eigen.cc

// The path of an instruction set (for tests that compare paths in one process; the CPU
// must support it), and the one in use (active_isa()'s).
const GemmPath& gemm_path(Isa isa);
const GemmPath& active_gemm_path();

// The epilogue on rows [i0, i0 + rows) of c (c_rows points at row i0), every product
// already added in: row and column biases, ReLU, the keep mask, the dot (rows taken in
// order: call it on row ranges in increasing order). Scalar; for the paths that do not
// fuse it into their stores.
void apply_epilogue(const Epilogue& e, Index i0, Index rows, Index n, float* c_rows, Index ldc);

}  // namespace xplore::nn::detail
