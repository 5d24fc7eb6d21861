// SPDX-License-Identifier: MIT
// The instruction set the SDK's kernels run on. libxplore_sdk carries its matrix products
// for AVX-512, for AVX2 with FMA and for baseline x86-64 in one library, and picks the
// best one the CPU has once, at first use (cpuid); the environment variable XPLORE_ISA
// (avx512, avx2 or baseline) asks for a lower one, for tests and comparisons. AVX-512 and
// AVX2 give the same bits for every product (one chain of fused multiply-adds per value, in
// k order); the baseline path (Eigen's kernel, no FMA) has sums of its own.
#pragma once

#include <string>
#include <string_view>

namespace xplore::nn {

enum class Isa { baseline, avx2, avx512 };

// "baseline", "avx2" or "avx512"
std::string_view isa_name(Isa isa);

// The best instruction set this CPU (and its OS) supports.
Isa best_supported_isa();

// The one in use: XPLORE_ISA when set, else best_supported_isa(). Throws
// std::runtime_error naming XPLORE_ISA when it holds anything else than one of the three
// names, or one this CPU does not support.
Isa active_isa();

// One line for logs: "avx2 (best this CPU supports: avx2)" or, when XPLORE_ISA chose it,
// "baseline (XPLORE_ISA=baseline; best this CPU supports: avx2)". Throws as active_isa().
std::string isa_description();

}  // namespace xplore::nn
