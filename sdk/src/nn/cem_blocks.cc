// SPDX-License-Identifier: MIT
// CEM's sampling blocks for baseline x86-64 (Eigen's SSE2 packets), and the choice between
// them and the AVX ones by the instruction set in use.
#define CEM_BLOCKS_NAMESPACE baseline_blocks
#define CEM_BLOCKS_ALIGNMENT Eigen::Aligned16
#include "cem_blocks.inc"

namespace xplore::nn::detail {

const CemBlocks kBaselineCemBlocks{baseline_blocks::normals, baseline_blocks::sample_group};

const CemBlocks& cem_blocks(Isa isa) { return isa == Isa::baseline ? kBaselineCemBlocks : kAvxCemBlocks; }

const CemBlocks& active_cem_blocks() {
  static const CemBlocks& blocks = cem_blocks(active_isa());
  return blocks;
}

}  // namespace xplore::nn::detail
