// SPDX-License-Identifier: MIT
// A broken input for tests/isa/baseline_code.sh: an AVX2 target pragma that holds past the
// kernel it was meant for, as it would in a unity batch, so an ordinary function after it
// is vectorised with 256-bit registers or compiled to AVX encodings. The check must refuse
// this library for each.
#pragma GCC target("avx2")

extern "C" void xplore_fixture_scale(float* x, int n) {
  for (int i = 0; i < n; ++i) x[i] *= 2.0f;
}

// ... and a scalar one, AVX-encoded on 128-bit registers only (vaddss): no %ymm to see, so
// the check must find the instruction encoding itself
extern "C" float xplore_fixture_add(float a, float b) { return a + b; }
