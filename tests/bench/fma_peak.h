// The single-core FMA peak of this machine, measured, for benchmarks that report FLOP/s
// and the fraction of the peak they reach. Header-only; include it from any *_bench.cc.
//
// The peak is what one thread gets from independent chains of fused multiply-adds on the
// widest vectors the build targets (-march=native: AVX-512 where the CPU has it, else
// AVX2+FMA; SSE2 multiply-adds or scalar code without FMA), in FLOP per CPU second (an
// FMA is 2 FLOP). report_flops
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

namespace xplore::bench {

struct FmaPeak {
  double flops_per_s = 0;  // FLOP per CPU second on one thread
  int lanes = 1;           // floats per vector FMA
  const char* isa = "";    // "avx512", "avx2", "sse2" or "scalar"
  long iterations = 0;     // fma_chains iterations of one ~50 ms run
};

namespace detail {

inline double thread_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

#if defined(__AVX512F__) && (defined(__x86_64__) || defined(__i386__))
// independent chains: more than FMA latency (4 cycles) x FMA pipes (2) on current
// cores, and with the two constants within the vector registers (32 here, 16 with AVX2)
constexpr int kChains = 16;
constexpr int kLanes = 16;
constexpr const char* kIsa = "avx512";
using Vec = __m512;
inline Vec vset(float x) { return _mm512_set1_ps(x); }
inline Vec vfma(Vec a, Vec b, Vec c) { return _mm512_fmadd_ps(a, b, c); }
inline Vec vadd(Vec a, Vec b) { return _mm512_add_ps(a, b); }
inline float vsum(Vec a) {  // not _mm512_reduce_add_ps: GCC 12 warns inside it
  alignas(64) float v[16];
  _mm512_store_ps(v, a);
  float s = 0;
  for (float x : v) s += x;
  return s;
}
#elif defined(__FMA__) && defined(__AVX__) && (defined(__x86_64__) || defined(__i386__))
constexpr int kChains = 12;
constexpr int kLanes = 8;
constexpr const char* kIsa = "avx2";
using Vec = __m256;
inline Vec vset(float x) { return _mm256_set1_ps(x); }
inline Vec vfma(Vec a, Vec b, Vec c) { return _mm256_fmadd_ps(a, b, c); }
inline Vec vadd(Vec a, Vec b) { return _mm256_add_ps(a, b); }
inline float vsum(Vec a) {
  alignas(32) float v[8];
  _mm256_store_ps(v, a);
  float s = 0;
  for (float x : v) s += x;
  return s;
}
#elif defined(__SSE2__) && (defined(__x86_64__) || defined(__i386__))
// no FMA: a multiply and an add (still 2 FLOP), as Eigen's SSE kernels do
constexpr int kChains = 12;
constexpr int kLanes = 4;
constexpr const char* kIsa = "sse2";
using Vec = __m128;
inline Vec vset(float x) { return _mm_set1_ps(x); }
inline Vec vfma(Vec a, Vec b, Vec c) { return _mm_add_ps(_mm_mul_ps(a, b), c); }
inline Vec vadd(Vec a, Vec b) { return _mm_add_ps(a, b); }
inline float vsum(Vec a) {
  alignas(16) float v[4];
  _mm_store_ps(v, a);
  return v[0] + v[1] + v[2] + v[3];
}
#else
constexpr int kChains = 12;
constexpr int kLanes = 1;
constexpr const char* kIsa = "scalar";
using Vec = float;
inline Vec vset(float x) { return x; }
inline Vec vfma(Vec a, Vec b, Vec c) { return a * b + c; }  // std::fma would be a library call
inline Vec vadd(Vec a, Vec b) { return a + b; }
inline float vsum(Vec a) { return a; }
#endif

// iterations x kChains vector FMAs; the result depends on every one, so none is dropped
[[gnu::noinline]] inline float fma_chains(long iterations, float seed) {
  Vec acc[kChains];
  for (int i = 0; i < kChains; ++i) acc[i] = vset(seed + 0.01f * static_cast<float>(i));
  const Vec m = vset(0.9999999f), c = vset(1e-7f);
  for (long it = 0; it < iterations; ++it) {
#pragma GCC unroll 16
    for (int i = 0; i < kChains; ++i) acc[i] = vfma(acc[i], m, c);
  }
  Vec total = acc[0];
  for (int i = 1; i < kChains; ++i) total = vadd(total, acc[i]);
  return vsum(total);
}

// The best FLOP per CPU second of `runs` runs of `iterations` on this thread
inline double best_rate(long iterations, int runs) {
  volatile float sink = 0;
  double best = 0;
  for (int run = 0; run < runs; ++run) {
    const double t0 = thread_cpu_seconds();
    sink = sink + fma_chains(iterations, 1.0f + 1e-3f * static_cast<float>(run));
    const double seconds = thread_cpu_seconds() - t0;
    best = std::max(best, 2.0 * kChains * kLanes * static_cast<double>(iterations) / seconds);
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
    p.lanes = kLanes;
    p.isa = kIsa;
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
  std::snprintf(text, sizeof text, "%.1f GFLOP/s (%s, %d floats per FMA, one thread)", p.flops_per_s * 1e-9, p.isa,
                p.lanes);
  benchmark::AddCustomContext("fma_peak", text);
}

// CPU time from construction, of this thread (the default) or, with
// CLOCK_PROCESS_CPUTIME_ID, of every thread of the process: start one right before a
// benchmark's `for (auto _ : state)` loop and hand it to report_flops after the loop.
class CpuTimer {
 public:
  explicit CpuTimer(clockid_t clock = CLOCK_THREAD_CPUTIME_ID) : clock_(clock), start_(now()) {}
  double seconds() const { return now() - start_; }

 private:
  double now() const {
    timespec t{};
    clock_gettime(clock_, &t);
    return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
  }
  clockid_t clock_;
  double start_;
};

// Sets the counters FLOP (per iteration), GFLOP/s and peak for a benchmark whose every
// iteration does `flops_per_iteration` FLOP on `threads` threads: the rate is per
// `threads` CPU seconds of the loop (a worker that spins waiting for work counts as busy;
// time spent descheduled does not), and peak is its fraction of `threads` times
// fma_peak_now(), measured as the loop ends (plain values, so the table shows no "/s"
// suffix).
inline void report_flops(benchmark::State& state, double flops_per_iteration, const CpuTimer& loop, int threads = 1) {
  const double seconds = loop.seconds() / threads;
  const double rate = seconds > 0 ? flops_per_iteration * static_cast<double>(state.iterations()) / seconds : 0.0;
  state.counters["FLOP"] = flops_per_iteration;
  state.counters["GFLOP/s"] = rate * 1e-9;
  state.counters["peak"] = rate / (fma_peak_now() * threads);
}

}  // namespace xplore::bench
