// SPDX-License-Identifier: MIT
// Env steps per second through the MuJoCo plugin (loaded as a .so, called through the Env
// interface) against a raw mj_step loop on the same model with the same actions.
//
//   build/tests/bench/mujoco_bench [--benchmark_filter=HalfCheetah]
//
// Each benchmark iteration is one env step (frame skip mj_steps); the counter env_steps/s
// of a Plugin run divided by that of the matching Raw run is the plugin's speed ratio.
#include <benchmark/benchmark.h>
#include <dlfcn.h>
#include <mujoco/mujoco.h>

#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "xplore/plugin.h"
#include "xplore/rng.h"

namespace {

struct Task {
  const char* id;
  const char* model_file;
  int frame_skip;
  int episode_steps;
};
const Task kCheetah{"mujoco/HalfCheetah-v2", "half_cheetah.xml", 5, 1000};

// a fixed table of uniform actions, cycled by both loops
std::vector<float> action_table(std::size_t dim, std::size_t rows) {
  xplore::Rng rng(99);
  std::vector<float> a(dim * rows);
  for (float& x : a) x = rng.uniform(-1.0f, 1.0f);
  return a;
}

// the plugin .so, opened once for the whole program and never closed
const xplore::ComponentRegistry& plugin_components() {
  static const xplore::ComponentRegistry* registry = [] {
    void* handle = dlopen(XPLORE_MUJOCO_PLUGIN, RTLD_NOW | RTLD_LOCAL);
    if (!handle) throw std::runtime_error(std::string("dlopen: ") + dlerror());
    auto entry = reinterpret_cast<const xplore::PluginDescriptor* (*)()>(dlsym(handle, xplore::kEntryPointSymbol));
    if (!entry) throw std::runtime_error("no entry point in " XPLORE_MUJOCO_PLUGIN);
    return entry()->components();
  }();
  return *registry;
}

std::unique_ptr<xplore::Env> make_plugin_env(const char* id) {
  for (const auto& c : plugin_components().entries()) {
    if (c.id == id) return c.make_env(xplore::apply_schema(c.schema, xplore::Params{}), xplore::EnvContext{"bench"});
  }
  throw std::runtime_error(std::string("no component ") + id);
}

void plugin_steps(benchmark::State& state, const Task& task) {
  auto env = make_plugin_env(task.id);
  const std::size_t act_dim = env->spec().action.dim();
  std::vector<float> obs(env->spec().observation.dim());
  const auto actions = action_table(act_dim, 1024);
  std::size_t row = 0;
  env->reset(1, obs);
  for (auto _ : state) {
    const std::span<const float> a(actions.data() + act_dim * row, act_dim);
    const xplore::StepResult r = env->step(a, obs);
    if (r.terminated || r.truncated) env->reset(std::nullopt, obs);
    row = (row + 1) % 1024;
    benchmark::DoNotOptimize(obs.data());
  }
  state.counters["env_steps/s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void raw_steps(benchmark::State& state, const Task& task) {
  const auto path = std::filesystem::path(XPLORE_MUJOCO_PLUGIN).parent_path() / "mujoco_models" / task.model_file;
  char error[1024] = "";
  mjModel* m = mj_loadXML(path.c_str(), nullptr, error, sizeof error);
  if (!m) {
    state.SkipWithError(error);
    return;
  }
  mjData* d = mj_makeData(m);
  const auto actions = action_table(static_cast<std::size_t>(m->nu), 1024);
  std::size_t row = 0;
  int t = 0;
  mj_forward(m, d);
  for (auto _ : state) {
    for (int i = 0; i < m->nu; ++i) d->ctrl[i] = actions[m->nu * row + i];
    for (int k = 0; k < task.frame_skip; ++k) mj_step(m, d);
    if (++t == task.episode_steps) {
      mj_resetData(m, d);
      mj_forward(m, d);
      t = 0;
    }
    row = (row + 1) % 1024;
    benchmark::DoNotOptimize(d->qpos);
  }
  state.counters["env_steps/s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  mj_deleteData(d);
  mj_deleteModel(m);
}

void BM_HalfCheetah_Raw(benchmark::State& s) { raw_steps(s, kCheetah); }
void BM_HalfCheetah_Plugin(benchmark::State& s) { plugin_steps(s, kCheetah); }

// repeated, so drift in the machine's speed shows in the spread; rates are per CPU second.
// (Fetch has no raw twin here: its start state and mocap moves are the env's own work.)
BENCHMARK(BM_HalfCheetah_Raw)->MinTime(2.0)->Repetitions(3);
BENCHMARK(BM_HalfCheetah_Plugin)->MinTime(2.0)->Repetitions(3);

}  // namespace

BENCHMARK_MAIN();
