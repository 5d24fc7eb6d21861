// SPDX-License-Identifier: MIT
// The single-core FMA peak of this machine, measured, for benchmarks that report FLOP/s
// and the fraction of the peak they reach. Header-only; include it from any *_bench.cc.
//
// The peak is what one thread gets from independent chains of fused multiply-adds on the
// vectors of the instruction set the SDK's kernels run on (xplore/nn/isa.h: 512-bit FMAs
// for avx512, 256-bit FMAs for avx2, SSE2 multiplies and adds for baseline), in FLOP per
// CPU second (an FMA is 2 FLOP), so XPLORE_ISA=avx2 on an AVX-512 machine is measured
// against the AVX2 peak. report_flops
// divides a benchmark's FLOP by the CPU time of its loop too, so the figures compare like
// for like on a machine that other work shares.
#pragma once

#include <benchmark/benchmark.h>
#include <time.h>
#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "xplore/nn/isa.h"

namespace xplore::bench {

struct FmaPeak {
  double flops_per_s = 0;  // FLOP per CPU second on one thread
  int lanes = 1;           // floats per vector FMA
  std::string isa;         // "avx512", "avx2" or "baseline" (the kernels' instruction set)
  long iterations = 0;     // fma_chains iterations of one ~50 ms run
};

namespace detail {

inline double thread_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// Independent chains of multiply-adds on the vectors of each instruction set: more
// chains than FMA latency (4 cycles) x FMA pipes (2) on current cores, and within the
// vector registers (32 with AVX-512, 16 below). Each is compiled for its instruction set
// by a target attribute and called only on a CPU that has it. The result depends on every
// multiply-add, so none is dropped.
struct Chains {
  int chains;
  int lanes;
};

#if defined(__x86_64__) || defined(__i386__)
constexpr Chains kAvx512{16, 16};
[[gnu::target("avx512f"), gnu::noinline]] inline float fma_chains_avx512(long iterations, float seed) {
  __m512 acc[16];
  for (int i = 0; i < 16; ++i) acc[i] = _mm512_set1_ps(seed + 0.01f * static_cast<float>(i));
  const __m512 m = _mm512_set1_ps(0.9999999f), c = _mm512_set1_ps(1e-7f);
  for (long it = 0; it < iterations; ++it) {
#pragma GCC unroll 16
    for (int i = 0; i < 16; ++i) acc[i] = _mm512_fmadd_ps(acc[i], m, c);
  }
  for (int i = 1; i < 16; ++i) acc[0] = _mm512_add_ps(acc[0], acc[i]);
  alignas(64) float v[16];  // not _mm512_reduce_add_ps: GCC 12 warns inside it
  _mm512_store_ps(v, acc[0]);
  float s = 0;
  for (float x : v) s += x;
  return s;
}

constexpr Chains kAvx2{12, 8};
[[gnu::target("avx2,fma"), gnu::noinline]] inline float fma_chains_avx2(long iterations, float seed) {
  __m256 acc[12];
  for (int i = 0; i < 12; ++i) acc[i] = _mm256_set1_ps(seed + 0.01f * static_cast<float>(i));
  const __m256 m = _mm256_set1_ps(0.9999999f), c = _mm256_set1_ps(1e-7f);
  for (long it = 0; it < iterations; ++it) {
#pragma GCC unroll 12
    for (int i = 0; i < 12; ++i) acc[i] = _mm256_fmadd_ps(acc[i], m, c);
  }
  for (int i = 1; i < 12; ++i) acc[0] = _mm256_add_ps(acc[0], acc[i]);
  alignas(32) float v[8];
  _mm256_store_ps(v, acc[0]);
  float s = 0;
  for (float x : v) s += x;
  return s;
}

// baseline: no FMA, a multiply and an add (still 2 FLOP), as Eigen's SSE2 kernel does
constexpr Chains kBaseline{12, 4};
[[gnu::noinline]] inline float fma_chains_baseline(long iterations, float seed) {
  __m128 acc[12];
  for (int i = 0; i < 12; ++i) acc[i] = _mm_set1_ps(seed + 0.01f * static_cast<float>(i));
  const __m128 m = _mm_set1_ps(0.9999999f), c = _mm_set1_ps(1e-7f);
  for (long it = 0; it < iterations; ++it) {
#pragma GCC unroll 12
    for (int i = 0; i < 12; ++i) acc[i] = _mm_add_ps(_mm_mul_ps(acc[i], m), c);
  }
  for (int i = 1; i < 12; ++i) acc[0] = _mm_add_ps(acc[0], acc[i]);
  alignas(16) float v[4];
  _mm_store_ps(v, acc[0]);
  return v[0] + v[1] + v[2] + v[3];
}
#else
constexpr Chains kBaseline{12, 1};
[[gnu::noinline]] inline float fma_chains_baseline(long iterations, float seed) {
  float acc[12];
  for (int i = 0; i < 12; ++i) acc[i] = seed + 0.01f * static_cast<float>(i);
  for (long it = 0; it < iterations; ++it)
    for (int i = 0; i < 12; ++i) acc[i] = acc[i] * 0.9999999f + 1e-7f;
  float s = 0;
  for (float x : acc) s += x;
  return s;
}
#endif

// the chains of the instruction set the SDK's kernels use (xplore/nn/isa.h)
inline Chains active_chains() {
#if defined(__x86_64__) || defined(__i386__)
  switch (xplore::nn::active_isa()) {
    case xplore::nn::Isa::avx512:
      return kAvx512;
    case xplore::nn::Isa::avx2:
      return kAvx2;
    case xplore::nn::Isa::baseline:
      break;
  }
#endif
  return kBaseline;
}

inline float fma_chains(long iterations, float seed) {
#if defined(__x86_64__) || defined(__i386__)
  switch (xplore::nn::active_isa()) {
    case xplore::nn::Isa::avx512:
      return fma_chains_avx512(iterations, seed);
    case xplore::nn::Isa::avx2:
      return fma_chains_avx2(iterations, seed);
    case xplore::nn::Isa::baseline:
      break;
  }
#endif
  return fma_chains_baseline(iterations, seed);
}

// The best FLOP per CPU second of `runs` runs of `iterations` on this thread
inline double best_rate(long iterations, int runs) {
  volatile float sink = 0;
  double best = 0;
  for (int run = 0; run < runs; ++run) {
    const double t0 = thread_cpu_seconds();
    sink = sink + fma_chains(iterations, 1.0f + 1e-3f * static_cast<float>(run));
    const double seconds = thread_cpu_seconds() - t0;
    const Chains c = active_chains();
    best = std::max(best, 2.0 * c.chains * c.lanes * static_cast<double>(iterations) / seconds);
  }
  return best;
}

}  // namespace detail

// Measures once per program (the best of several ~50 ms runs, after a warm-up that lets
// the clock settle) and remembers the result.
inline const FmaPeak& fma_peak() {
  static const FmaPeak peak = [] {
    using namespace detail;
    volatile float sink = 0;
    long iterations = 1 << 16;
    // grow the run until it takes about 50 ms of CPU time
    for (;;) {
      const double t0 = thread_cpu_seconds();
      sink = sink + fma_chains(iterations, 1.0f);
      if (thread_cpu_seconds() - t0 > 0.05) break;
      iterations *= 2;
    }
    FmaPeak p;
    p.flops_per_s = best_rate(iterations, 7);
    p.lanes = active_chains().lanes;
    p.isa = std::string(xplore::nn::isa_name(xplore::nn::active_isa()));
    p.iterations = iterations;
    return p;
  }();
  return peak;
}

// The peak again, now: the best of three ~8 ms runs on this thread. This machine's clock
// moves with its load (the peak measured here ranges over about 10%), so a benchmark's
// fraction of the peak is taken against one measured right after its loop.
inline double fma_peak_now() { return detail::best_rate(std::max(1L, fma_peak().iterations / 6), 3); }

// Adds the peak to the benchmark's context line (printed once before the table).
inline void add_fma_peak_context() {
  const FmaPeak& p = fma_peak();
  char text[96];
  std::snprintf(text, sizeof text, "%.1f GFLOP/s (%s, %d floats per FMA, one thread)", p.flops_per_s * 1e-9, p.isa.c_str(),
                p.lanes);
  benchmark::AddCustomContext("fma_peak", text);
}

// CPU time from construction, of this thread (the default) or, with
// CLOCK_PROCESS_CPUTIME_ID, of every thread of the process, and wall time beside it:
// start one right before a benchmark's `for (auto _ : state)` loop and hand it to
// report_flops after the loop.
class LoopTimer {
 public:
  explicit LoopTimer(clockid_t clock = CLOCK_THREAD_CPUTIME_ID) : clock_(clock), start_(now(clock)), wall_start_(now(CLOCK_MONOTONIC)) {}
  double seconds() const { return now(clock_) - start_; }
  double wall_seconds() const { return now(CLOCK_MONOTONIC) - wall_start_; }

 private:
  static double now(clockid_t clock) {
    timespec t{};
    clock_gettime(clock, &t);
    return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
  }
  clockid_t clock_;
  double start_, wall_start_;
};

// Sets the counters FLOP (per iteration), GFLOP/s, peak and peak_wall for a benchmark
// whose every iteration does `flops_per_iteration` FLOP on `threads` threads: the rate is
// per `threads` CPU seconds of the loop (a worker that spins waiting for work counts as
// busy; time spent descheduled does not), peak is its fraction of `threads` times
// fma_peak_now(), measured as the loop ends, and peak_wall the same fraction from the
// loop's wall time, which also counts the time the machine gave to other work (plain
// values, so the table shows no "/s" suffix).
inline void report_flops(benchmark::State& state, double flops_per_iteration, const LoopTimer& loop, int threads = 1) {
  const double flops = flops_per_iteration * static_cast<double>(state.iterations());
  const double seconds = loop.seconds() / threads, wall = loop.wall_seconds();
  const double rate = seconds > 0 ? flops / seconds : 0.0;
  const double peak = fma_peak_now() * threads;
  state.counters["FLOP"] = flops_per_iteration;
  state.counters["GFLOP/s"] = rate * 1e-9;
  state.counters["peak"] = rate / peak;
  state.counters["peak_wall"] = wall > 0 ? flops / wall / peak : 0.0;
}

}  // namespace xplore::bench
