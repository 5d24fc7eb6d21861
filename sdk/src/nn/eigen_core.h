// SPDX-License-Identifier: MIT
// Eigen/Core, included the one way the SDK's kernels include it: without the warnings GCC
// 12 gives inside its own AVX-512 headers (_mm512_undefined_ps, a false positive) and
// Eigen 3.4's unused variables when it is not included as a system header.
#pragma once

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wunused-variable"
#include <Eigen/Core>
#pragma GCC diagnostic pop
