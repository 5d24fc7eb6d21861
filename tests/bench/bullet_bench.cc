// SPDX-License-Identifier: MIT
// Env steps per second of the Bullet cheetah against the MuJoCo cheetah, both loaded as
// plugin .so files and called through the Env interface with the same actions.
//
//   build/tests/bench/bullet_bench [--benchmark_filter=Ratio]
//
// BM_*_Plugin: one env step per benchmark iteration. BM_Ratio interleaves the two engines
// in blocks of 250 steps inside one run and reports both rates (per thread CPU second)
// and bullet/mujoco, so drift in the machine's speed hits both alike.
#include <benchmark/benchmark.h>
#include <dlfcn.h>

#include <time.h>

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "xplore/plugin.h"
#include "xplore/rng.h"

namespace {

std::vector<float> action_table(std::size_t dim, std::size_t rows) {
  xplore::Rng rng(99);
  std::vector<float> a(dim * rows);
  for (float& x : a) x = rng.uniform(-1.0f, 1.0f);
  return a;
}

// a plugin .so, opened once for the whole program and never closed
const xplore::ComponentRegistry& components(const char* file) {
  void* handle = dlopen(file, RTLD_NOW | RTLD_LOCAL);
  if (!handle) throw std::runtime_error(std::string("dlopen: ") + dlerror());
  auto entry = reinterpret_cast<const xplore::PluginDescriptor* (*)()>(dlsym(handle, xplore::kEntryPointSymbol));
  if (!entry) throw std::runtime_error(std::string("no entry point in ") + file);
  return *entry()->components();
}

std::unique_ptr<xplore::Env> make_env(const char* file, const char* id) {
  static const xplore::ComponentRegistry& mujoco = components(XPLORE_MUJOCO_PLUGIN);
  static const xplore::ComponentRegistry& bullet = components(XPLORE_BULLET_PLUGIN);
  const xplore::ComponentRegistry& r = std::string(file) == XPLORE_MUJOCO_PLUGIN ? mujoco : bullet;
  for (const auto& c : r.entries()) {
    if (c.id == id) return c.make_env(xplore::apply_schema(c.schema, xplore::Params{}), xplore::EnvContext{"bench"});
  }
  throw std::runtime_error(std::string("no component ") + id);
}

// steps an env through the shared action table, resetting at episode ends
struct Stepper {
  std::unique_ptr<xplore::Env> env;
  std::vector<float> obs, actions;
  std::size_t row = 0;

  Stepper(const char* file, const char* id) : env(make_env(file, id)) {
    obs.resize(env->spec().observation.dim());
    actions = action_table(env->spec().action.dim(), 1024);
    env->reset(1, obs);
  }
  void step() {
    const std::size_t dim = env->spec().action.dim();
    const xplore::StepResult r = env->step(std::span<const float>(actions.data() + dim * row, dim), obs);
    if (r.terminated || r.truncated) env->reset(std::nullopt, obs);
    row = (row + 1) % 1024;
    benchmark::DoNotOptimize(obs.data());
  }
};

void plugin_steps(benchmark::State& state, const char* file, const char* id) {
  Stepper s(file, id);
  for (auto _ : state) s.step();
  state.counters["env_steps/s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_MuJoCo_Plugin(benchmark::State& s) { plugin_steps(s, XPLORE_MUJOCO_PLUGIN, "mujoco/HalfCheetah-v2"); }
void BM_Bullet_Plugin(benchmark::State& s) { plugin_steps(s, XPLORE_BULLET_PLUGIN, "bullet/HalfCheetah-v2"); }

void BM_Ratio(benchmark::State& state) {
  Stepper mujoco(XPLORE_MUJOCO_PLUGIN, "mujoco/HalfCheetah-v2");
  Stepper bullet(XPLORE_BULLET_PLUGIN, "bullet/HalfCheetah-v2");
  // thread CPU time, so other processes on a shared machine do not bias either engine
  auto now = [] {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
  };
  double mujoco_s = 0, bullet_s = 0;
  std::int64_t steps = 0;
  constexpr int kBlock = 250;
  for (auto _ : state) {
    const double t0 = now();
    for (int i = 0; i < kBlock; ++i) mujoco.step();
    const double t1 = now();
    for (int i = 0; i < kBlock; ++i) bullet.step();
    const double t2 = now();
    mujoco_s += t1 - t0;
    bullet_s += t2 - t1;
    steps += kBlock;
  }
  state.counters["mujoco_steps/s"] = static_cast<double>(steps) / mujoco_s;
  state.counters["bullet_steps/s"] = static_cast<double>(steps) / bullet_s;
  state.counters["bullet/mujoco"] = mujoco_s / bullet_s;
}

BENCHMARK(BM_MuJoCo_Plugin)->MinTime(2.0)->Repetitions(3);
BENCHMARK(BM_Bullet_Plugin)->MinTime(2.0)->Repetitions(3);
BENCHMARK(BM_Ratio)->MinTime(4.0)->Repetitions(3);

}  // namespace

BENCHMARK_MAIN();
