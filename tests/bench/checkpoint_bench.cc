// SPDX-License-Identifier: MIT
// Checkpoint cost for a full 1M-transition replay stream of HalfCheetah's sizes
// (obs 17, action 6): archive, serialise, and the atomic write (fsync included).
#include <benchmark/benchmark.h>

#include <filesystem>

#include "run_store.h"
#include "xplore/archive.h"
#include "xplore/replay.h"

namespace {

void BM_CheckpointFullReplay(benchmark::State& state) {
  const std::size_t capacity = static_cast<std::size_t>(state.range(0));
  xplore::ReplayBuffer stream(capacity, 17, 6);
  std::vector<float> obs(17, 0.5f), next(17, 0.25f), act(6, 0.1f);
  for (std::size_t i = 0; i < capacity; ++i) stream.add(obs, act, 1.0f, next, false);
  const auto dir = std::filesystem::temp_directory_path() / "xplore_checkpoint_bench";
  std::filesystem::remove_all(dir);
  xplore::kernel::RunStore store(dir, xplore::kernel::RunStore::Mode::replace);
  std::size_t bytes = 0;
  for (auto _ : state) {
    xplore::ArchiveWriter w;
    auto s = w.scope("stream0");
    stream.save(s);
    const auto data = w.serialize();
    bytes = data.size();
    store.write_file("checkpoints/bench.ckpt", std::string(data.begin(), data.end()));
  }
  state.counters["MiB"] = static_cast<double>(bytes) / (1 << 20);
  state.counters["MiB_per_s"] = benchmark::Counter(static_cast<double>(bytes) / (1 << 20), benchmark::Counter::kIsIterationInvariantRate);
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_CheckpointFullReplay)->Arg(1000000)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
