// SPDX-License-Identifier: MIT
// FLOP/s of the SDK's convolution on MinAtar's shapes (Young and Tian 2019): a batch of 32
// images of 10x10x4 through conv 16 3x3 stride 1, alone and inside the whole MinAtar
// Q-network (conv -> ReLU -> dense 128 -> ReLU -> dense 6).
//
//   build/bin/conv_bench [--benchmark_filter=QNetwork] [--benchmark_repetitions=5]
//
// Each benchmark reports FLOP (per iteration, matrix-product work only: 2 per
// multiply-add; bias, activations and the im2col copy are not counted), GFLOP/s, and peak:
// the fraction of this machine's single-core FMA peak, which the program measures first
// (fma_peak.h; shown in the context line). Rates are per CPU second, as the peak is;
// peak_wall is the same fraction from wall time.
#include <benchmark/benchmark.h>

#include <vector>

#include "fma_peak.h"
#include "xplore/nn/conv.h"
#include "xplore/nn/mlp.h"
#include "xplore/rng.h"

namespace {

using xplore::nn::Activation;
using xplore::nn::Conv2d;
using xplore::nn::ConvShape;
using xplore::nn::Mlp;

constexpr int kBatch = 32;
constexpr ConvShape kMinAtarConv{10, 10, 4, 16, 3, 1};
constexpr int kHidden = 128, kActions = 6;

// one product of the patch matrix (batch x out pixels, patch_dim) with the filters
double conv_product_flops(const ConvShape& s, int rows) {
  return 2.0 * rows * s.out_height() * s.out_width() * s.filters * s.patch_dim();
}

std::vector<float> random_values(std::size_t n, std::uint64_t seed) {
  xplore::Rng rng(seed);
  std::vector<float> v(n);
  for (float& x : v) x = rng.uniform(-1.0f, 1.0f);
  return v;
}

// conv forward only: one product
void BM_MinAtarConv_Forward(benchmark::State& state) {
  Conv2d conv(kMinAtarConv, Activation::relu);
  xplore::Rng rng(1);
  conv.init(rng);
  const auto x = random_values(static_cast<std::size_t>(kBatch) * kMinAtarConv.input_dim(), 2);
  conv.reserve(kBatch);
  const xplore::bench::LoopTimer loop;
  for (auto _ : state) {
    const auto y = conv.forward(x.data(), kBatch);
    benchmark::DoNotOptimize(y.data());
  }
  xplore::bench::report_flops(state, conv_product_flops(kMinAtarConv, kBatch), loop);
}

// forward and backward for the weights and bias (the first layer of a network needs no
// input gradient): three products; with_input_grad adds dL/dx and col2im, four products
void conv_forward_backward(benchmark::State& state, bool with_input_grad) {
  Conv2d conv(kMinAtarConv, Activation::relu);
  xplore::Rng rng(1);
  conv.init(rng);
  const auto x = random_values(static_cast<std::size_t>(kBatch) * kMinAtarConv.input_dim(), 2);
  const auto dy = random_values(static_cast<std::size_t>(kBatch) * kMinAtarConv.output_dim(), 3);
  std::vector<float> dx(x.size());
  conv.reserve(kBatch);
  const xplore::bench::LoopTimer loop;
  for (auto _ : state) {
    conv.forward(x.data(), kBatch);
    conv.zero_grad();
    conv.backward(dy.data(), with_input_grad ? dx.data() : nullptr);
    benchmark::DoNotOptimize(conv.grads().data());
    benchmark::DoNotOptimize(dx.data());
  }
  xplore::bench::report_flops(state, (with_input_grad ? 4 : 3) * conv_product_flops(kMinAtarConv, kBatch), loop);
}
void BM_MinAtarConv_ForwardBackward(benchmark::State& s) { conv_forward_backward(s, false); }
void BM_MinAtarConv_ForwardBackwardInputGrad(benchmark::State& s) { conv_forward_backward(s, true); }

// MinAtar's DQN: conv 16 3x3 -> ReLU -> dense 1024 -> 128 -> ReLU -> dense 6, forward and
// backward of a batch (dL/dQ given), the work of one training step's online network
void BM_MinAtarQNetwork_ForwardBackward(benchmark::State& state) {
  Conv2d conv(kMinAtarConv, Activation::relu);
  Mlp dense({kMinAtarConv.output_dim(), kHidden, kActions}, Activation::relu, Activation::identity);
  xplore::Rng rng(1);
  conv.init(rng);
  dense.init(rng);
  const auto x = random_values(static_cast<std::size_t>(kBatch) * kMinAtarConv.input_dim(), 2);
  const auto dq = random_values(static_cast<std::size_t>(kBatch) * kActions, 3);
  std::vector<float> dfeatures(static_cast<std::size_t>(kBatch) * kMinAtarConv.output_dim());
  conv.reserve(kBatch);
  const xplore::bench::LoopTimer loop;
  for (auto _ : state) {
    const auto features = conv.forward(x.data(), kBatch);
    dense.forward(features.data(), kBatch);
    conv.zero_grad();
    dense.zero_grad();
    dense.backward(dq.data(), dfeatures.data());
    conv.backward(dfeatures.data());
    benchmark::DoNotOptimize(conv.grads().data());
    benchmark::DoNotOptimize(dense.grads().data());
  }
  // conv: forward and weight gradient; each dense layer: forward, weight gradient and
  // input gradient (the first dense layer's feeds the conv)
  const double dense_product = 2.0 * kBatch * (static_cast<double>(kMinAtarConv.output_dim()) * kHidden +
                                               static_cast<double>(kHidden) * kActions);
  xplore::bench::report_flops(state, 2 * conv_product_flops(kMinAtarConv, kBatch) + 3 * dense_product, loop);
}

// forward only (acting and the target network's part of an update)
void BM_MinAtarQNetwork_Forward(benchmark::State& state) {
  Conv2d conv(kMinAtarConv, Activation::relu);
  Mlp dense({kMinAtarConv.output_dim(), kHidden, kActions}, Activation::relu, Activation::identity);
  xplore::Rng rng(1);
  conv.init(rng);
  dense.init(rng);
  const auto x = random_values(static_cast<std::size_t>(kBatch) * kMinAtarConv.input_dim(), 2);
  conv.reserve(kBatch);
  const xplore::bench::LoopTimer loop;
  for (auto _ : state) {
    const auto features = conv.forward(x.data(), kBatch);
    const auto q = dense.forward(features.data(), kBatch);
    benchmark::DoNotOptimize(q.data());
  }
  const double dense_product = 2.0 * kBatch * (static_cast<double>(kMinAtarConv.output_dim()) * kHidden +
                                               static_cast<double>(kHidden) * kActions);
  xplore::bench::report_flops(state, conv_product_flops(kMinAtarConv, kBatch) + dense_product, loop);
}

BENCHMARK(BM_MinAtarConv_Forward)->Unit(benchmark::kMicrosecond)->MinTime(1.0);
BENCHMARK(BM_MinAtarConv_ForwardBackward)->Unit(benchmark::kMicrosecond)->MinTime(1.0);
BENCHMARK(BM_MinAtarConv_ForwardBackwardInputGrad)->Unit(benchmark::kMicrosecond)->MinTime(1.0);
BENCHMARK(BM_MinAtarQNetwork_Forward)->Unit(benchmark::kMicrosecond)->MinTime(1.0);
BENCHMARK(BM_MinAtarQNetwork_ForwardBackward)->Unit(benchmark::kMicrosecond)->MinTime(1.0);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  xplore::bench::add_fma_peak_context();  // measured before any benchmark runs
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
