// The steady-state training loop, over experiments built by the kernel from real manifests
// with the plugins of this build: once warm it allocates nothing, counted over more
// iterations of what the trainer does every step (the explorer acts, the env steps, the
// transition goes to its stream and to the explorer, episodes end and reset, and the
// explorer's batch trains the learner), at one and at two threads; and its results are
// the same bits at one, two and three threads.
#include <gtest/gtest.h>

#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include "experiment.h"
#include "loader.h"
#include "manifest.h"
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

// The trainer's steady state, one iteration: every actor acts and stores, then one update.
class Loop {
 public:
  explicit Loop(Experiment& x) : x_(x) {
    const auto& spec = x.spec;
    for (std::size_t i = 0; i < x.streams.size(); ++i) {
      obs_.emplace_back(spec.observation.dim());
      next_.emplace_back(spec.observation.dim());
      action_.emplace_back(spec.action.dim());
      steps_.push_back(0);
      x.actor_envs[i]->reset(100 + i, obs_.back());
      streams_.push_back(x.streams[i].get());
    }
    batch_.resize(static_cast<std::size_t>(x.trainer.batch_size), spec.observation.dim(), spec.action.dim());
  }

  // uniformly random actions until every stream can fill a batch, as the trainer's warm-up
  void fill(int steps) {
    xplore::Rng rng(3);
    for (int t = 0; t < steps; ++t)
      for (std::size_t i = 0; i < streams_.size(); ++i) {
        x_.spec.action.sample(rng, action_[i]);
        store(i);
      }
  }

  void iterate(int iterations) {
    for (int t = 0; t < iterations; ++t) {
      for (std::size_t i = 0; i < streams_.size(); ++i) {
        x_.explorer->act(static_cast<int>(i), obs_[i], action_[i]);
        store(i);
      }
      x_.explorer->make_batch(streams_, batch_);
      x_.learner->update(batch_);
      x_.explorer->update(streams_);
    }
  }

 private:
  void store(std::size_t i) {
    auto& env = *x_.actor_envs[i];
    auto r = env.step(action_[i], next_[i]);
    if (++steps_[i] >= x_.spec.max_episode_steps) r.truncated = true;
    streams_[i]->add(obs_[i], action_[i], r.reward, next_[i], r.terminated);
    x_.explorer->observe(static_cast<int>(i),
                         xplore::TransitionView{obs_[i], action_[i], r.reward, next_[i], r.terminated, r.truncated});
    if (r.terminated || r.truncated) {
      env.reset(std::nullopt, obs_[i]);
      steps_[i] = 0;
    } else {
      obs_[i].swap(next_[i]);
    }
  }

  Experiment& x_;
  std::vector<std::vector<float>> obs_, next_, action_;
  std::vector<std::int64_t> steps_;
  std::vector<xplore::ReplayBuffer*> streams_;
  xplore::Batch batch_;
};

std::unique_ptr<Experiment> build(const Case& c, int threads) {
  xplore::kernel::PluginLoader loader;
  loader.load_folders({XPLORE_PLUGIN_DIR});
  auto overrides = c.overrides;
  overrides.push_back("run.threads=" + std::to_string(threads));
  return xplore::kernel::build_experiment(
      xplore::kernel::load_manifest(fs::path(XPLORE_SOURCE_DIR) / c.manifest, overrides), loader);
}

class TrainingLoop : public ::testing::TestWithParam<std::tuple<Case, int>> {};

TEST_P(TrainingLoop, AllocatesNothingOnceWarm) {
#if !defined(XPLORE_COUNT_ALLOCS)
  GTEST_SKIP() << "allocations are not counted in this build (sanitizer or non-glibc)";
#else
  const auto& [c, threads] = GetParam();
  auto x = build(c, threads);
  Loop loop(*x);
  loop.fill(static_cast<int>(x->trainer.batch_size) + 50);
  // long enough for episodes to end and reset, and for delayed target updates to run
  loop.iterate(300);
  g_allocs = 0;
  g_counting = true;
  loop.iterate(300);
  g_counting = false;
  EXPECT_EQ(g_allocs.load(), 0) << c.name << " at " << threads << " thread(s)";

  // the counter does see what a plugin allocates: a report builds metric names
  g_allocs = 0;
  g_counting = true;
  xplore::Metrics metrics;
  x->explorer->report(metrics);
  g_counting = false;
  EXPECT_GT(g_allocs.load(), 0) << "the explorer's report allocated nothing the counter saw";
#endif
}

// everything a learner and an explorer keep, after the same iterations
std::vector<std::uint8_t> state_after(const Case& c, int threads, int iterations) {
  auto x = build(c, threads);
  Loop loop(*x);
  loop.fill(static_cast<int>(x->trainer.batch_size) + 50);
  loop.iterate(iterations);
  xplore::ArchiveWriter out;
  xplore::ArchiveWriter learner = out.scope("learner"), explorer = out.scope("explorer");
  x->learner->save(learner);
  x->explorer->save(explorer);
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
