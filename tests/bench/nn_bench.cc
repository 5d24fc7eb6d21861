// SPDX-License-Identifier: MIT
// The hot path of QXplore with TD3-CEM at the paper's sizes (HalfCheetah: 17 observations,
// 6 actions, critics 23-256-256-1, batch 128, CEM 64 samples / 6 elites / 2 iterations),
// from one network step up to one whole training iteration through the kernel and plugins.
//
//   build/bin/nn_bench [--benchmark_filter=CemTargets] [--benchmark_repetitions=3]
//   tests/bench/compare_pytorch.sh      (the same workloads in PyTorch, side by side)
//
// Every benchmark takes a thread count (threads:1, threads:2) and reports FLOP per
// iteration (matrix-product work only, 2 per multiply-add: forward, the weight gradients,
// and the input gradients of every layer but the first; bias, activations, Adam, CEM's
// sampling and sorting are not counted, though their time is), GFLOP/s, and peak: the
// fraction of the FMA peak of that many cores, which the program measures first on one
// core (fma_peak.h; the context line). Rates are per CPU second of the process over the
// thread count (see report()), so a loaded machine's figures stay comparable; peak_wall
// is the same fraction from the loop's wall time.
#include <benchmark/benchmark.h>

#include <time.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "experiment.h"
#include "fma_peak.h"
#include "loader.h"
#include "manifest.h"
#include "xplore/nn/cem.h"
#include "xplore/nn/mlp.h"
#include "xplore/nn/optim.h"
#include "xplore/nn/parallel.h"
#include "xplore/rng.h"
#include "../../sdk/src/nn/gemm.h"

namespace {

namespace fs = std::filesystem;
using xplore::Rng;
using xplore::nn::Activation;
using xplore::nn::Mlp;

constexpr int kObs = 17, kAct = 6, kHidden = 256;
constexpr int kSamples = 64, kElites = 6, kIterations = 2;
constexpr int kTargetBatch = 128;

// ---- FLOP counts ------------------------------------------------------------------------

// one layer's products for `rows` rows
double layer_flops(double rows, double in, double out) { return 2.0 * rows * in * out; }

// a critic 23-256-256-1: forward; forward + backward (no input gradient of layer 0)
double critic_forward_flops(double rows) {
  return layer_flops(rows, kObs + kAct, kHidden) + layer_flops(rows, kHidden, kHidden) + layer_flops(rows, kHidden, 1);
}
double critic_train_flops(double rows) {
  return 2 * critic_forward_flops(rows) + layer_flops(rows, kHidden, kHidden) + layer_flops(rows, kHidden, 1);
}

// The critic and CEM sizes of a CEM workload: the paper's (a 23-256-256-1 critic, CEM
// 64/6/2), or the quickstart's and the reference studies' small one (MountainCar's 2 + 1
// inputs, 32-unit layers, CEM 32/4/2: most of this machine's learning runs are this size)
struct CemShape {
  int obs, act, hidden, samples, elites, iterations;
};
constexpr CemShape kPaperCem{kObs, kAct, kHidden, kSamples, kElites, kIterations};
constexpr CemShape kSmallCem{2, 1, 32, 32, 4, 2};

// CEM for `groups` states: the state part of the first layer once per state and
// iteration, the action part and the rest once per candidate
double cem_flops(double groups, const CemShape& c = kPaperCem) {
  const double rows = groups * c.samples;
  return c.iterations * (layer_flops(groups, c.obs, c.hidden) + layer_flops(rows, c.act, c.hidden) +
                         layer_flops(rows, c.hidden, c.hidden) + layer_flops(rows, c.hidden, 1));
}

// a TD3-CEM critic update: CEM next actions on the target Q1, both target critics at the
// next actions, and a training step of both critics
double td3_update_flops(double rows) { return cem_flops(rows) + 2 * critic_forward_flops(rows) + 2 * critic_train_flops(rows); }

// r_x on Qx's batch: Q's TD error (CEM target, both target critics, Q1 at the batch)
double td_error_flops(double rows) { return cem_flops(rows) + 3 * critic_forward_flops(rows); }

// ---- helpers ----------------------------------------------------------------------------

int threads_of(const benchmark::State& state) { return static_cast<int>(state.range(0)); }

std::vector<float> random_values(std::size_t n, std::uint64_t seed, float low = -1, float high = 1) {
  Rng rng(seed);
  std::vector<float> v(n);
  for (float& x : v) x = rng.uniform(low, high);
  return v;
}

Mlp make_critic(std::uint64_t seed, int threads) {
  Mlp net({kObs + kAct, kHidden, kHidden, 1}, Activation::relu);
  Rng rng(seed);
  net.init(rng);
  net.set_threads(threads);
  return net;
}

// the loop's CPU time over every thread, and the rate against `threads` cores' peak
using xplore::bench::LoopTimer;
LoopTimer process_timer() { return LoopTimer(CLOCK_PROCESS_CPUTIME_ID); }
void report(benchmark::State& state, double flops_per_iteration, const LoopTimer& loop) {
  xplore::bench::report_flops(state, flops_per_iteration, loop, threads_of(state));
}

// ---- the matrix product itself ----------------------------------------------------------

// c (m x 256) = a (m x 256) * w^T (w: 256 x 256 row-major, transposed once per call), as a
// 256-wide layer's forward: m = 256 (a batch) and m = 8192 (CEM's candidates for 128 states)
void BM_Gemm(benchmark::State& state) {
  const int m = static_cast<int>(state.range(1)), n = 256, k = 256;
  const auto a = random_values(static_cast<std::size_t>(m) * k, 1), w = random_values(static_cast<std::size_t>(n) * k, 2);
  std::vector<float> c(static_cast<std::size_t>(m) * n), storage;
  namespace d = xplore::nn::detail;
  const LoopTimer loop = process_timer();
  for (auto _ : state) {
    const auto b = d::prepare_b(k, n, w.data(), k, true, storage, threads_of(state));
    d::gemm(m, a.data(), k, false, b, c.data(), n, d::Epilogue{.accumulate = false}, threads_of(state));
    benchmark::DoNotOptimize(c.data());
  }
  report(state, 2.0 * m * n * k, loop);
}

// ---- the thread pool's hand-over ---------------------------------------------------------

// One job of `threads` parts that each touch only their own counter (a cache line apart):
// the time the pool takes to hand a job to its workers and hear back, the fixed cost every
// parallel product and CEM phase pays (wall time per job; CPU time counts the spinning).
// Not a workload: it only runs at 2 threads and more.
void BM_PoolHandover(benchmark::State& state) {
  const int threads = threads_of(state);
  struct alignas(64) Counter {
    long n = 0;
  };
  std::vector<Counter> counters(static_cast<std::size_t>(threads));
  auto touch = [&](int part, int) { ++counters[static_cast<std::size_t>(part)].n; };
  for (auto _ : state) {
    xplore::nn::parallel_for(threads, threads, touch);
    benchmark::DoNotOptimize(counters.data());
  }
  state.SetItemsProcessed(state.iterations());
}

// ---- network workloads ------------------------------------------------------------------

// one training step of a 23-256-256-1 MLP on 256 rows: forward, MSE gradient, backward, Adam
void BM_MlpTrainStep(benchmark::State& state) {
  constexpr int rows = 256;
  Mlp net = make_critic(1, threads_of(state));
  xplore::nn::Adam adam(net.num_params(), {});
  const auto x = random_values(static_cast<std::size_t>(rows) * (kObs + kAct), 2);
  const auto target = random_values(rows, 3);
  std::vector<float> dy(rows);
  const LoopTimer loop = process_timer();
  for (auto _ : state) {
    net.zero_grad();
    const auto y = net.forward(x.data(), rows);
    for (int r = 0; r < rows; ++r) dy[r] = 2.0f / rows * (y[r] - target[r]);
    net.backward(dy.data());
    adam.step(net.params(), net.grads());
  }
  report(state, critic_train_flops(rows), loop);
}

// CEM over Q for `groups` states at once (one state: acting; 128: the TD target), as
// TD3-CEM runs it
void run_cem(benchmark::State& state, int groups, const CemShape& c = kPaperCem) {
  Mlp net({c.obs + c.act, c.hidden, c.hidden, 1}, Activation::relu);
  Rng init(1);
  net.init(init);
  net.set_threads(threads_of(state));
  const auto obs = random_values(static_cast<std::size_t>(groups) * c.obs, 2);
  xplore::nn::Cem cem(c.act, {.samples = c.samples, .elites = c.elites, .iterations = c.iterations});
  cem.set_threads(threads_of(state));
  std::vector<float> best(static_cast<std::size_t>(groups) * c.act);
  Rng rng(4);
  const LoopTimer loop = process_timer();
  for (auto _ : state) {
    cem.maximize_critic(groups, rng, net, obs.data(), best.data());
    benchmark::DoNotOptimize(best.data());
  }
  report(state, cem_flops(groups, c), loop);
}

void BM_CemAct(benchmark::State& state) { run_cem(state, 1); }
void BM_CemTargets(benchmark::State& state) { run_cem(state, kTargetBatch); }
// the quickstart's TD target: 128 states of MountainCar through a 3-32-32-1 critic
void BM_CemTargetsSmall(benchmark::State& state) { run_cem(state, kTargetBatch, kSmallCem); }

// ---- through the kernel and the plugins -------------------------------------------------

// The QXplore HalfCheetah experiment of experiments/bench, built by the kernel from its
// manifest with the plugins of this build, and replay streams filled by random actions.
struct Rig {
  std::unique_ptr<xplore::kernel::Experiment> x;
  std::vector<xplore::ReplayBuffer*> streams;
  xplore::Batch batch;

  explicit Rig(int threads) {
    xplore::kernel::PluginLoader loader;
    loader.load_folders({XPLORE_PLUGIN_DIR});
    auto manifest = xplore::kernel::load_manifest(fs::path(XPLORE_SOURCE_DIR) / "experiments/bench/qxplore_half_cheetah.toml",
                                                  {"run.threads=" + std::to_string(threads)});
    x = xplore::kernel::build_experiment(std::move(manifest), loader);
    const auto& spec = x->spec;
    Rng rng(7);
    std::vector<float> obs(spec.observation.dim()), next(spec.observation.dim()), action(spec.action.dim());
    for (std::size_t i = 0; i < x->streams.size(); ++i) {
      auto& env = *x->actor_envs[i];
      env.reset(i + 1, obs);
      for (int t = 0; t < 2000; ++t) {
        spec.action.sample(rng, action);
        const auto r = env.step(action, next);
        x->streams[i]->add(obs, action, r.reward, next, r.terminated);
        if (r.terminated || (t + 1) % 1000 == 0) env.reset(std::nullopt, obs);
        else obs.swap(next);
      }
      streams.push_back(x->streams[i].get());
    }
    batch.resize(static_cast<std::size_t>(x->trainer.batch_size), spec.observation.dim(), spec.action.dim());
  }
};

// the learner's update on a batch of 128 from Q's stream: a TD3-CEM critic update
void BM_Td3CemCriticUpdate(benchmark::State& state) {
  Rig rig(threads_of(state));
  Rng rng(8);
  rig.streams[0]->sample(rng, 0, rig.batch.size(), rig.batch);
  const LoopTimer loop = process_timer();
  for (auto _ : state) rig.x->learner->update(rig.batch);
  report(state, td3_update_flops(static_cast<double>(rig.batch.size())), loop);
}

// one QXplore training iteration as the trainer runs it: mixed batches, r_x on Qx's batch
// from Q's networks, Q's update, Qx's update
void BM_QXploreIteration(benchmark::State& state) {
  Rig rig(threads_of(state));
  const LoopTimer loop = process_timer();
  for (auto _ : state) {
    rig.x->explorer->make_batch(rig.streams, rig.batch);
    rig.x->learner->update(rig.batch);
    rig.x->explorer->update(rig.streams);
  }
  const double rows = static_cast<double>(rig.batch.size());
  report(state, td_error_flops(rows) + 2 * td3_update_flops(rows), loop);
}

// one env step through the plugin boundary (random actions, resets counted in)
void BM_EnvStep(benchmark::State& state) {
  Rig rig(1);
  auto& env = *rig.x->actor_envs[0];
  const auto& spec = rig.x->spec;
  std::vector<float> obs(spec.observation.dim()), action(spec.action.dim());
  Rng rng(9);
  env.reset(1, obs);
  int t = 0;
  for (auto _ : state) {
    spec.action.sample(rng, action);
    const auto r = env.step(action, obs);
    if (r.terminated || ++t % 1000 == 0) env.reset(std::nullopt, obs);
  }
  state.SetItemsProcessed(state.iterations());
}

// the thread counts every workload runs at: 1 and 2, or XPLORE_BENCH_THREADS (e.g. "1,2,3",
// as the sanitizer run of tests/bench/CMakeLists.txt takes them)
std::vector<std::int64_t> bench_threads() {
  std::vector<std::int64_t> counts;
  const char* env = std::getenv("XPLORE_BENCH_THREADS");
  std::string list = env && *env ? env : "1,2";
  for (std::size_t at = 0; at <= list.size();) {
    const std::size_t comma = std::min(list.find(',', at), list.size());
    const int n = std::atoi(list.substr(at, comma - at).c_str());
    if (n < 1 || n > 64) {
      std::fprintf(stderr, "nn_bench: XPLORE_BENCH_THREADS='%s': expected thread counts 1-64, comma-separated\n",
                   list.c_str());
      std::exit(2);
    }
    counts.push_back(n);
    at = comma + 1;
  }
  return counts;
}

void thread_args(benchmark::internal::Benchmark* b) {
  b->ArgName("threads")->Unit(benchmark::kMillisecond);
  for (const auto n : bench_threads()) b->Arg(n);
}

BENCHMARK(BM_Gemm)->ArgNames({"threads", "m"})->ArgsProduct({bench_threads(), {256, 8192}})->Unit(benchmark::kMicrosecond);
// the hand-over at every thread count above 1 (at 1 there is none: the parts run inline)
void handover_args(benchmark::internal::Benchmark* b) {
  b->ArgName("threads")->Unit(benchmark::kNanosecond);
  for (const auto n : bench_threads())
    if (n > 1) b->Arg(n);
}
BENCHMARK(BM_PoolHandover)->Apply(handover_args);
BENCHMARK(BM_MlpTrainStep)->Apply(thread_args);
BENCHMARK(BM_CemAct)->Apply(thread_args)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CemTargets)->Apply(thread_args);
BENCHMARK(BM_CemTargetsSmall)->Apply(thread_args);
BENCHMARK(BM_Td3CemCriticUpdate)->Apply(thread_args);
BENCHMARK(BM_QXploreIteration)->Apply(thread_args);
BENCHMARK(BM_EnvStep)->Unit(benchmark::kMicrosecond);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  // an XPLORE_ISA the CPU lacks (or a misspelt one) is named and exits 2, as xplore does
  try {
    xplore::bench::add_fma_peak_context();
    benchmark::RunSpecifiedBenchmarks();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "nn_bench: error: %s\n", e.what());
    return 2;
  }
  benchmark::Shutdown();
  return 0;
}
