// SPDX-License-Identifier: MIT
// Assembling an experiment from a validated manifest.
#include "experiment.h"

#include <cstdio>
#include <thread>

namespace xplore::kernel {

ParamSchema run_schema() {
  ParamSchema s;
  s.add_string("name", "", "name of the run (default: the manifest's file name)");
  s.add_int("seed", 0, "run seed; every random stream derives from it by name").range(0, 9.0e18);
  s.add_int("threads", 0, "thread budget for every component (0 = all cores)").range(0, 1024);
  s.add_string("output", "runs", "folder that holds run folders, relative to the manifest");
  s.add_real("factory_timeout_s", 120, "a plugin factory that has not returned after this many seconds stops the kernel "
                                       "(nothing is written by then)")
      .range(0.001, 1e6);
  return s;
}

ParamSchema trainer_schema() {
  ParamSchema s;
  s.add_int("total_steps", 10000, "training iterations; each actor takes one env step per iteration").range(1, 1e12);
  s.add_int("warmup_steps", 1000, "iterations of uniformly random actions before training starts").range(0, 1e12);
  s.add_int("train_every", 1, "iterations between training steps").range(1, 1e6);
  s.add_int("updates_per_train", 1, "learner and explorer updates per training step").range(1, 1000);
  s.add_int("batch_size", 128, "rows in every learner batch").range(1, 1 << 20);
  s.add_int("replay_capacity", 1000000, "transitions kept per actor stream").range(1, 1e10);
  s.add_int("eval_every", 5000,
            "iterations between evaluations (and metrics rows); 0: no evaluation, and one metrics row at the last "
            "step with its evaluation columns empty")
      .range(0, 1e12);
  s.add_int("eval_episodes", 10, "greedy episodes per evaluation and policy").range(1, 100000);
  s.add_int("checkpoint_every", 0,
            "iterations between checkpoints (0: none); written at the first iteration after that where the run "
            "can be continued exactly")
      .range(0, 1e12);
  s.add_bool("progress", true, "print a progress line while training");
  s.add_string("on_nan", "stop",
               "what a non-finite observation or reward from the env does: \"stop\" the run with an error naming "
               "env and step (the last checkpoint stays resumable), or \"skip-episode\": drop that transition, "
               "count it, and start a new episode")
      .one_of({"stop", "skip-episode"});
  return s;
}

namespace {

// MemAvailable from /proc/meminfo, in bytes (0 when it cannot be read).
double available_memory_bytes() {
  std::FILE* f = std::fopen("/proc/meminfo", "r");
  if (!f) return 0;
  char line[256];
  double kib = 0;
  while (std::fgets(line, sizeof line, f))
    if (std::sscanf(line, "MemAvailable: %lf kB", &kib) == 1) break;
  std::fclose(f);
  return kib * 1024.0;
}

Params merged(const Params& base, const Params& overrides) {
  Params out = base;
  for (const auto& [k, e] : overrides.entries()) out.set(k, e.value, e.source);
  return out;
}

}  // namespace

std::unique_ptr<Experiment> build_experiment(Manifest manifest, const PluginLoader& loader) {
  auto x = std::make_unique<Experiment>();
  x->manifest = std::move(manifest);
  x->plugins = loader.plugins();
  auto& m = x->manifest;

  x->run_params = validate(m.run, run_schema(), "[run]");
  x->trainer_params = validate(m.trainer, trainer_schema(), "[trainer]");
  auto& r = x->run;
  r.name = x->run_params.get_string("name");
  // the name is one folder inside run.output: "../x" or "/x" would put the run elsewhere
  if (r.name == "." || r.name == ".." || r.name.find_first_of(std::string("/\0", 2)) != std::string::npos)
    throw ManifestError(x->run_params.source("name").describe() + ": 'name' = " + format_param_value(r.name) +
                        " is not a plain folder name (no '/', not '.' or '..'): it names the run's folder inside "
                        "run.output in [run]");
  if (r.name.empty()) r.name = m.file.stem().string();
  r.seed = x->run_params.get_int("seed");
  r.threads = static_cast<int>(x->run_params.get_int("threads"));
  r.factory_timeout_s = x->run_params.get_real("factory_timeout_s");
  set_factory_timeout(r.factory_timeout_s);
  if (r.threads == 0) r.threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const std::filesystem::path out = x->run_params.get_string("output");
  r.output = out.is_absolute() ? out : m.dir / out;

  auto& t = x->trainer;
  const auto& tp = x->trainer_params;
  t.total_steps = tp.get_int("total_steps");
  t.warmup_steps = tp.get_int("warmup_steps");
  t.train_every = tp.get_int("train_every");
  t.updates_per_train = tp.get_int("updates_per_train");
  t.batch_size = tp.get_int("batch_size");
  t.replay_capacity = tp.get_int("replay_capacity");
  t.eval_every = tp.get_int("eval_every");
  t.eval_episodes = tp.get_int("eval_episodes");
  t.checkpoint_every = tp.get_int("checkpoint_every");
  t.progress = tp.get_bool("progress");
  t.skip_nan_episodes = tp.get_string("on_nan") == "skip-episode";

  auto lookup = [&](const Section& s, ComponentKind kind) {
    try {
      return loader.find(s.id, kind);
    } catch (const UnknownComponent& e) {
      throw ManifestError(s.id_source.describe() + ": " + e.what());
    }
  };
  x->env_ref = lookup(m.env, ComponentKind::env);
  x->learner_ref = lookup(m.learner, ComponentKind::learner);
  x->explorer_ref = lookup(m.explorer, ComponentKind::explorer);
  x->env_params = validate(m.env, x->env_ref.entry->schema, "[env] (" + m.env.id + ")");
  x->learner_params = validate(m.learner, x->learner_ref.entry->schema, "[learner] (" + m.learner.id + ")");
  x->explorer_params = validate(m.explorer, x->explorer_ref.entry->schema, "[explorer] (" + m.explorer.id + ")");

  x->root = Rng(static_cast<std::uint64_t>(r.seed));
  x->eval_env = make_env(x->env_ref, x->env_params, EnvContext{"eval"});
  x->spec = x->eval_env->spec();
  if (auto why = x->spec.observation.validate(); !why.empty())
    throw ComponentError(describe(x->env_ref) + ": observation space is malformed: " + why);
  if (auto why = x->spec.action.validate(); !why.empty())
    throw ComponentError(describe(x->env_ref) + ": action space is malformed: " + why);
  if (auto why = check_measure_names(x->spec.episode_measures); !why.empty())
    throw ComponentError(describe(x->env_ref) + ": spec().episode_measures: " + why);

  LearnerContext lctx{x->spec, x->root.derive("learner"), r.threads, "learner"};
  auto learner = std::make_shared<GuardedLearner>(make_learner(x->learner_ref, x->learner_params, lctx),
                                                  describe(x->learner_ref), *x->clock);
  learner->set_batch_maker(describe(x->explorer_ref));
  x->learner = learner;

  ExplorerContext ectx;
  ectx.spec = x->spec;
  ectx.learner = x->learner.get();
  ectx.rng = x->root.derive("explorer");
  ectx.threads = r.threads;
  ectx.batch_size = static_cast<std::size_t>(t.batch_size);
  Experiment* self = x.get();
  ectx.make_learner = [self](const Params& overrides, const std::string& name) {
    // overrides are validated against the learner's schema like a manifest table
    Section s;
    s.name = "learner";
    s.params = merged(self->learner_params, overrides);
    const Params p = validate(s, self->learner_ref.entry->schema, "[learner] overrides for " + name);
    LearnerContext c{self->spec, self->root.derive(name), self->run.threads, name};
    auto l = std::make_shared<GuardedLearner>(make_learner(self->learner_ref, p, c),
                                              describe(self->learner_ref) + " (instance '" + name + "')", *self->clock);
    l->set_batch_maker(describe(self->explorer_ref));
    self->extra_learners.push_back(l);
    return std::shared_ptr<Learner>(l);
  };
  x->explorer = std::make_shared<GuardedExplorer>(make_explorer(x->explorer_ref, x->explorer_params, ectx),
                                                  describe(x->explorer_ref), *x->clock);

  const int actors = x->explorer->num_actors();
  if (actors < 1) throw ComponentError(describe(x->explorer_ref) + ": num_actors() must be at least 1");
  // the actors' names become parts of metric columns (env/q_actor/x_max)
  if (const std::string why = check_actor_names(*x->explorer); !why.empty())
    throw ComponentError(describe(x->explorer_ref) + ": " + why);
  const std::size_t obs_dim = x->spec.observation.dim(), act_dim = x->spec.action.dim();
  const double bytes = static_cast<double>(ReplayBuffer::bytes_for(t.replay_capacity, obs_dim, act_dim)) * actors;
  std::printf("replay: %d stream%s x %lld transitions x (%zu obs + %zu action) floats = %.1f MiB\n", actors,
              actors > 1 ? "s" : "", static_cast<long long>(t.replay_capacity), obs_dim, act_dim, bytes / (1 << 20));
  if (const double available = available_memory_bytes(); available > 0 && bytes > 0.9 * available)
    throw ManifestError(x->trainer_params.source("replay_capacity").describe() + ": replay memory of " +
                        std::to_string(static_cast<long long>(bytes / (1 << 20))) + " MiB does not fit in the " +
                        std::to_string(static_cast<long long>(available / (1 << 20))) +
                        " MiB this machine has available; lower trainer.replay_capacity");
  // checkpoints: the newest two and one being written, each up to a full replay
  if (t.checkpoint_every > 0) {
    std::filesystem::path probe = r.output;
    while (!probe.empty() && !std::filesystem::exists(probe)) probe = probe.parent_path();
    std::error_code ec;
    const auto space = std::filesystem::space(probe.empty() ? "." : probe, ec);
    const double needed = 3.0 * bytes;
    if (!ec && static_cast<double>(space.available) < needed)
      throw ManifestError(x->trainer_params.source("checkpoint_every").describe() + ": checkpoints need up to " +
                          std::to_string(static_cast<long long>(needed / (1 << 20))) + " MiB at " + r.output.string() +
                          ", which has " + std::to_string(static_cast<long long>(space.available >> 20)) +
                          " MiB free; free space, lower trainer.replay_capacity, or set checkpoint_every = 0");
  }
  for (int i = 0; i < actors; ++i) {
    x->actor_envs.push_back(make_env(x->env_ref, x->env_params, EnvContext{"actor" + std::to_string(i)}));
    if (x->actor_envs.back()->spec().episode_measures != x->spec.episode_measures)
      throw ComponentError(describe(x->env_ref) + ": instance actor" + std::to_string(i) +
                           " names other episode measures than instance eval");
    x->streams.push_back(std::make_unique<ReplayBuffer>(t.replay_capacity, obs_dim, act_dim));
  }
  return x;
}

std::string Experiment::plugin_record() const {
  std::string out;
  for (const auto& p : plugins) out += p->sha256 + "  " + p->path.string() + "  " + p->name + " " + p->version + "\n";
  return out;
}

std::string Experiment::resolved_manifest() const {
  return render_resolved(manifest, {{"run", "", run_params},
                                    {"trainer", "", trainer_params},
                                    {"env", manifest.env.id, env_params},
                                    {"learner", manifest.learner.id, learner_params},
                                    {"explorer", manifest.explorer.id, explorer_params}});
}

}  // namespace xplore::kernel
