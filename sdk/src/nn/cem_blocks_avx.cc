// SPDX-License-Identifier: MIT
// CEM's sampling blocks on Eigen's 256-bit AVX packets: this file alone is compiled with
// -mavx2 -mno-fma (sdk/CMakeLists.txt), and runs only where the CPU has AVX2 (cem_blocks.h).
#if !defined(__AVX2__) || defined(__FMA__)
#error "cem_blocks_avx.cc must be compiled with -mavx2 -mno-fma"
#endif
#define CEM_BLOCKS_NAMESPACE avx2_blocks
#define CEM_BLOCKS_ALIGNMENT Eigen::Aligned32
#include "cem_blocks.inc"

namespace xplore::nn::detail {

const CemBlocks kAvxCemBlocks{avx2_blocks::normals, avx2_blocks::sample_group};

}  // namespace xplore::nn::detail
