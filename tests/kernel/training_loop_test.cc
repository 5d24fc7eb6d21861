// SPDX-License-Identifier: MIT
// The kernel's Trainer, over experiments built by the kernel from real manifests with the
// plugins of this build: once warm its loop allocates nothing, counted over 300
// iterations of what it does every step (the explorer acts, the env steps, the transition
// goes to its stream and to the explorer, episodes end and reset, and the explorer's
// batch trains the learner), at one and at two threads; and its results are the same
// bits at one, two and three threads.
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "experiment.h"
#include "loader.h"
#include "manifest.h"
#include "run_store.h"
#include "trainer.h"
#include "support/count_allocations.h"
#include "xplore/archive.h"

namespace {

namespace fs = std::filesystem;
using xplore::kernel::Experiment;

struct Case {
  const char* name;
  const char* manifest;
  std::vector<std::string> overrides;
};

// small networks and batches keep the test quick; the code paths are the full-size ones
const Case kCases[] = {
    {"qxplore_td3_cem_half_cheetah", "experiments/bench/qxplore_half_cheetah.toml",
     {"learner.hidden=48", "learner.cem_samples=16", "learner.cem_elites=4", "trainer.batch_size=32"}},
    {"td3_actor_pendulum", "experiments/bench/pendulum_td3_rltools.toml", {}},
    {"rnd_ddqn_deep_sea", "experiments/deep_sea/deep_sea_rnd.toml", {"trainer.batch_size=32"}},
    {"qxplore_ddqn_deep_sea", "experiments/deep_sea/deep_sea_qxplore.toml", {"trainer.batch_size=32"}},
    {"conv_ddqn_breakout", "experiments/minatar/breakout_ddqn.toml", {"trainer.batch_size=8"}},
};

// gtest names a parameter by its bytes otherwise
void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

// The kernel's own Trainer on a case: warm-up (uniformly random actions) until every
// stream can fill a batch, then `iterations` iterations of acting and training, with no
// evaluation, checkpoint or progress line before the end; `hook` sees every iteration.
struct TrainedRun {
  std::unique_ptr<Experiment> x;
  std::unique_ptr<xplore::kernel::RunStore> store;
};

constexpr int kWarmup = 150;  // past every case's batch size

TrainedRun train(const Case& c, int threads, int iterations, std::function<void(std::int64_t)> hook = {}) {
  xplore::kernel::PluginLoader loader;
  loader.load_folders({XPLORE_PLUGIN_DIR});
  auto overrides = c.overrides;
  for (const std::string& o : {"run.threads=" + std::to_string(threads), "trainer.warmup_steps=" + std::to_string(kWarmup),
                               "trainer.total_steps=" + std::to_string(kWarmup + iterations), std::string("trainer.eval_every=0"),
                               std::string("trainer.checkpoint_every=0"), std::string("trainer.progress=false")})
    overrides.push_back(o);
  TrainedRun r;
  r.x = xplore::kernel::build_experiment(
      xplore::kernel::load_manifest(fs::path(XPLORE_SOURCE_DIR) / c.manifest, overrides), loader);
  const fs::path dir = fs::path(::testing::TempDir()) / "training_loop" / (std::string(c.name) + "_t" + std::to_string(threads));
  r.store = std::make_unique<xplore::kernel::RunStore>(dir, xplore::kernel::RunStore::Mode::replace);
  xplore::kernel::Trainer trainer(*r.x, *r.store);
  trainer.on_iteration(std::move(hook));
  trainer.run();
  return r;
}

class TrainingLoop : public ::testing::TestWithParam<std::tuple<Case, int>> {};

TEST_P(TrainingLoop, AllocatesNothingOnceWarm) {
#if !defined(XPLORE_COUNT_ALLOCS)
  GTEST_SKIP() << "allocations are not counted in this build (sanitizer or non-glibc)";
#else
  const auto& [c, threads] = GetParam();
  // 300 iterations to warm (long enough for episodes to end and reset, and for delayed
  // target updates to run), then 300 counted
  constexpr int kWarm = 300, kCounted = 300;
  long counted_iterations = 0;
  train(c, threads, kWarm + kCounted, [&](std::int64_t step) {
    if (step == kWarmup + kWarm) {
      g_allocs = 0;
      g_counting = true;
    } else if (step == kWarmup + kWarm + kCounted) {
      g_counting = false;
    } else if (g_counting) {
      ++counted_iterations;
    }
  });
  EXPECT_EQ(counted_iterations, kCounted - 1) << "the counted window did not cover the iterations it should";
  EXPECT_EQ(g_allocs.load(), 0) << c.name << " at " << threads << " thread(s)";
#endif
}

TEST(TrainingLoopCounter, SeesWhatAPluginAllocates) {
#if !defined(XPLORE_COUNT_ALLOCS)
  GTEST_SKIP() << "allocations are not counted in this build (sanitizer or non-glibc)";
#else
  // the counter does see what a plugin allocates: a report builds metric names
  auto run = train(kCases[0], 1, 10);
  g_allocs = 0;
  g_counting = true;
  xplore::Metrics metrics;
  run.x->explorer->report(metrics);
  g_counting = false;
  EXPECT_GT(g_allocs.load(), 0) << "the explorer's report allocated nothing the counter saw";
#endif
}

// everything a learner and an explorer keep, after the same iterations
std::vector<std::uint8_t> state_after(const Case& c, int threads, int iterations) {
  auto run = train(c, threads, iterations);
  xplore::ArchiveWriter out;
  xplore::ArchiveWriter learner = out.scope("learner"), explorer = out.scope("explorer");
  run.x->learner->save(learner);
  run.x->explorer->save(explorer);
  return out.serialize();
}

class TrainingLoopBits : public ::testing::TestWithParam<Case> {};

TEST_P(TrainingLoopBits, AreTheSameAtOneTwoAndThreeThreads) {
  const Case& c = GetParam();
  const auto one = state_after(c, 1, 150);
  EXPECT_EQ(one, state_after(c, 2, 150)) << c.name << ": 2 threads against one";
  EXPECT_EQ(one, state_after(c, 3, 150)) << c.name << ": 3 threads against one";
}

INSTANTIATE_TEST_SUITE_P(Manifests, TrainingLoopBits, ::testing::ValuesIn(kCases),
                         [](const auto& info) { return std::string(info.param.name); });

INSTANTIATE_TEST_SUITE_P(Manifests, TrainingLoop, ::testing::Combine(::testing::ValuesIn(kCases), ::testing::Values(1, 2)),
                         [](const auto& info) {
                           return std::string(std::get<0>(info.param).name) + "_threads" +
                                  std::to_string(std::get<1>(info.param));
                         });

}  // namespace
