// SPDX-License-Identifier: MIT
// An experiment assembled from a manifest: settings, components, env instances and
// replay streams, all made and checked before a run folder exists.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "components.h"
#include "guarded.h"
#include "loader.h"
#include "manifest.h"
#include "xplore/replay.h"

namespace xplore::kernel {

// [run]: what the run is and where it goes.
struct RunSettings {
  std::string name;
  std::int64_t seed = 0;
  int threads = 1;
  std::filesystem::path output;  // folder that holds runs, resolved against the manifest
  double factory_timeout_s = 120;  // a plugin factory that takes longer stops the kernel
};

// [trainer]: the loop's budget and rhythm.
struct TrainerSettings {
  std::int64_t total_steps = 0;    // iterations; every actor steps once per iteration
  std::int64_t warmup_steps = 0;   // iterations of uniform random actions before training
  std::int64_t train_every = 1;
  std::int64_t updates_per_train = 1;
  std::int64_t batch_size = 128;
  std::int64_t replay_capacity = 0;  // per actor stream
  std::int64_t eval_every = 0;        // 0: no evaluation, one metrics row at the end
  std::int64_t eval_episodes = 10;
  std::int64_t checkpoint_every = 0;  // 0: no checkpoints
  bool progress = true;
  bool skip_nan_episodes = false;  // on_nan = "skip-episode" (else "stop")
};

ParamSchema run_schema();
ParamSchema trainer_schema();

struct Experiment {
  Manifest manifest;
  RunSettings run;
  TrainerSettings trainer;
  ComponentRef env_ref, learner_ref, explorer_ref;
  Params run_params, trainer_params, env_params, learner_params, explorer_params;
  EnvSpec spec;
  Rng root;
  // The learner and explorer behind their guards (guarded.h): every call the trainer or
  // the explorer makes is named on failure and its outputs checked. `clock` is the step
  // the guards report; the trainer keeps it current.
  std::unique_ptr<RunClock> clock = std::make_unique<RunClock>();
  std::shared_ptr<Learner> learner;
  std::shared_ptr<Explorer> explorer;
  std::vector<std::shared_ptr<Learner>> extra_learners;  // made for the explorer (Qx)
  std::vector<std::shared_ptr<Env>> actor_envs;
  std::shared_ptr<Env> eval_env;
  std::vector<std::unique_ptr<ReplayBuffer>> streams;
  std::vector<std::shared_ptr<const LoadedPlugin>> plugins;  // every plugin loaded, for the record

  // "sha256  path  name version" per loaded plugin, one a line.
  std::string plugin_record() const;

  // The resolved manifest (every parameter, defaults included) as TOML.
  std::string resolved_manifest() const;
};

// Validates every section, makes every component and env instance, and sizes the
// replay streams (reporting their memory before allocating). Throws ManifestError or
// ComponentError; nothing is written to disk.
std::unique_ptr<Experiment> build_experiment(Manifest manifest, const PluginLoader& loader);

}  // namespace xplore::kernel
