// SPDX-License-Identifier: MIT
// The `xplore` commands (commands.h): what each does once its command line is parsed.
#include "commands.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <thread>

#include "check.h"
#include "experiment.h"
#include "loader.h"
#include "manifest.h"
#include "new_plugin.h"
#include "plot.h"
#include "provenance.h"
#include "report.h"
#include "run_reader.h"
#include "run_store.h"
#include "sweep.h"
#include "sweep_runner.h"
#include "trainer.h"
#include "video_writer.h"

namespace xplore::kernel {
namespace {

namespace fs = std::filesystem;

std::vector<fs::path> as_paths(const std::vector<std::string>& v) { return {v.begin(), v.end()}; }

PluginLoader load_plugins(const std::vector<fs::path>& first, bool allow_writable) {
  PluginLoader loader;
  loader.set_allow_writable(allow_writable);
  std::vector<fs::path> folders = first;
  for (auto& p : PluginLoader::default_search_path()) folders.push_back(p);
  loader.load_folders(folders);
  return loader;
}

void print_summary(const TrainSummary& s, const fs::path& dir) {
  std::printf("\ndone: %lld steps in %.1f s (%.0f steps/s)\n", static_cast<long long>(s.steps), s.wall_seconds,
              static_cast<double>(s.steps) / std::max(1e-9, s.wall_seconds));
  if (s.final_eval.empty()) std::printf("  no evaluation (trainer.eval_every = 0)\n");
  for (const auto& [who, e] : s.final_eval) {
    std::printf("  final evaluation, %-10s return %8.1f +/- %.1f", who.c_str(), e.mean_return, e.std_return);
    if (!std::isnan(e.success_rate)) std::printf("  success %.0f%%", 100 * e.success_rate);
    std::printf("\n");
  }
  std::printf("  metrics: %s\n", (dir / "metrics.csv").c_str());
}

// Loads a manifest (with the overrides) and its plugins and assembles the experiment. On
// failure prints the error and returns null with `exit_code` set: usage for a manifest
// problem, failure for anything else. The experiment's components keep their plugins
// loaded, so the loader need not outlive this call.
std::unique_ptr<Experiment> assemble(const fs::path& manifest, const std::vector<std::string>& overrides,
                                     const PluginOptions& plugins, int& exit_code) {
  try {
    Manifest m = load_manifest(manifest, overrides);
    auto first = as_paths(plugins.paths);
    first.insert(first.end(), m.plugin_paths.begin(), m.plugin_paths.end());
    PluginLoader loader = load_plugins(first, plugins.allow_writable);
    for (const auto& f : loader.failures())
      std::fprintf(stderr, "warning: plugin %s not loaded: %s\n", f.path.c_str(), f.reason.c_str());
    return build_experiment(std::move(m), loader);
  } catch (const ManifestError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    exit_code = kExitUsage;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    exit_code = kExitFailure;
  }
  return nullptr;
}

// Heads a session of a run's log.txt: what happens (a start, a resume), when (UTC), and
// the build and machine it runs on.
void log_session(RunStore& store, const std::string& what) {
  const std::time_t now = std::time(nullptr);
  char when[32];
  std::strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  store.log("session: " + what + " at " + when);
  for (const auto& [key, value] : provenance()) store.log("  " + key + ": " + value);
}

// Trains the experiment of a manifest; a sweep file is refused unless `sweep_run` (it is
// then the base of one of its runs).
int run_manifest(const RunArgs& a, bool sweep_run) {
  if (!sweep_run) {
    try {
      if (load_manifest(a.manifest, a.overrides).is_sweep) {
        std::fprintf(stderr, "error: %s is a sweep (it has a [sweep] table): run it with `xplore sweep %s`\n",
                     a.manifest.c_str(), a.manifest.c_str());
        return kExitUsage;
      }
    } catch (const ManifestError&) {
      // assemble reports it
    }
  }
  int failed = 0;
  auto x = assemble(a.manifest, a.overrides, a.plugins, failed);
  if (!x) return failed;

  const fs::path dir = x->run.output / x->run.name / ("seed" + std::to_string(x->run.seed));
  try {
    RunStore store(dir, a.force ? RunStore::Mode::replace : RunStore::Mode::create);
    store.write_file("manifest.resolved.toml", x->resolved_manifest());
    store.write_file("plugins.txt", x->plugin_record());
    log_session(store, "start");
    std::printf("run %s: %s with %s and %s, seed %lld, %lld steps -> %s\n", x->run.name.c_str(), x->manifest.env.id.c_str(),
                x->manifest.learner.id.c_str(), x->manifest.explorer.id.c_str(), static_cast<long long>(x->run.seed),
                static_cast<long long>(x->trainer.total_steps), dir.c_str());
    std::fflush(stdout);
    Trainer trainer(*x, store);
    print_summary(trainer.run(), dir);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "\nerror: %s\n", e.what());
    return kExitFailure;
  }
  return 0;
}

// --output, --seeds, --variants and --set of a sweep command.
SweepOverrides sweep_overrides(const SweepArgs& a) {
  SweepOverrides o;
  // a path typed on the command line is relative to the working folder (a sweep file's
  // own output = "..." is relative to the file)
  if (!a.output.empty()) o.output = fs::absolute(a.output);
  o.seeds = a.seeds;
  o.variants = a.variants;
  o.settings = a.overrides;
  return o;
}

// The sweep a command names: a sweep file, or a sweep folder (which records its file).
Sweep sweep_named(const fs::path& path, const SweepOverrides& overrides) {
  if (fs::is_directory(path)) {
    std::ifstream in(path / "sweep_file");
    std::string file;
    if (!std::getline(in, file)) throw ManifestError(path.string() + ": not a sweep folder (no sweep_file)");
    fs::path dir = fs::absolute(path).lexically_normal();
    if (dir.filename().empty()) dir = dir.parent_path();  // a trailing '/'
    SweepOverrides o = overrides;
    o.output = dir.parent_path();  // wherever the folder is now
    return load_sweep(file, o);
  }
  return load_sweep(path, overrides);
}

// Runs `body`; a ManifestError it throws is a usage error, anything else a failure.
template <class Body>
int reporting_errors(Body&& body) {
  try {
    return body();
  } catch (const ManifestError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return kExitUsage;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return kExitFailure;
  }
}

std::vector<RunRecord> read_runs(const std::vector<std::string>& paths) {
  std::vector<RunRecord> runs;
  for (const auto& dir : find_runs(paths)) runs.push_back(read_run(dir));
  label_variants(runs);
  return runs;
}

std::string range_text(const ParamSpec& s) {
  if (!s.choices.empty()) {
    std::string out = "one of";
    for (const auto& c : s.choices) out += " " + c;
    return out;
  }
  char buf[96] = "";
  if (s.min && s.max) std::snprintf(buf, sizeof buf, "[%g, %g]", *s.min, *s.max);
  else if (s.min) std::snprintf(buf, sizeof buf, ">= %g", *s.min);
  else if (s.max) std::snprintf(buf, sizeof buf, "<= %g", *s.max);
  return buf;
}

}  // namespace

int cmd_run(const RunArgs& a) { return run_manifest(a, false); }

// Continues a run from its newest readable checkpoint, with the manifest it was started with.
int cmd_resume(const ResumeArgs& a) {
  const fs::path dir = a.run_dir;
  const fs::path manifest = dir / "manifest.resolved.toml";
  if (!fs::exists(manifest)) {
    std::fprintf(stderr, "error: %s is not a run folder (no manifest.resolved.toml)\n", dir.c_str());
    return kExitUsage;
  }
  int failed = 0;
  auto x = assemble(manifest, a.overrides, a.plugins, failed);
  if (!x) return failed;
  try {
    const auto checkpoint = latest_checkpoint(dir);
    const std::int64_t from = checkpoint ? checkpoint_step(*checkpoint) : 0;
    RunStore store(dir, RunStore::Mode::resume, from);
    Trainer trainer(*x, store);
    if (checkpoint) {
      trainer.restore(*checkpoint);
      std::printf("resume %s from %s (step %lld)\n", dir.c_str(), checkpoint->filename().c_str(), static_cast<long long>(from));
    } else {
      std::printf("resume %s: no checkpoint yet, starting from step 0\n", dir.c_str());
    }
    log_session(store, "resume from step " + std::to_string(from));
    {  // the plugins this session loaded, after those of the earlier sessions
      std::ifstream earlier(dir / "plugins.txt");
      std::string record((std::istreambuf_iterator<char>(earlier)), std::istreambuf_iterator<char>());
      record += "# resumed at step " + std::to_string(from) + "\n" + x->plugin_record();
      store.write_file("plugins.txt", record);
    }
    std::fflush(stdout);
    print_summary(trainer.run(), dir);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "\nerror: %s\n", e.what());
    return kExitFailure;
  }
  return 0;
}

int cmd_sweep(const SweepArgs& a) {
  return reporting_errors([&] {
    const Sweep sweep = load_sweep(a.file, sweep_overrides(a));
    // every run's manifest must load before any starts
    for (const auto& r : sweep.runs) load_manifest(sweep.base, r.overrides);
    fs::create_directories(sweep.dir);
    std::ofstream(sweep.dir / "sweep_file") << fs::absolute(sweep.file).string() << "\n";
    SweepOptions o;
    o.xplore = fs::read_symlink("/proc/self/exe");
    for (const auto& path : a.plugins.paths) o.run_args.insert(o.run_args.end(), {"--plugin-path", fs::absolute(path).string()});
    for (const auto& set : a.overrides) o.run_args.insert(o.run_args.end(), {"--set", set});
    if (!a.seeds.empty()) {
      std::string list;
      for (const auto seed : a.seeds) list += (list.empty() ? "" : ",") + std::to_string(seed);
      o.run_args.insert(o.run_args.end(), {"--seeds", list});
    }
    if (!a.variants.empty()) {
      std::string list;
      for (const auto& v : a.variants) list += (list.empty() ? "" : ",") + v;
      o.run_args.insert(o.run_args.end(), {"--variants", list});
    }
    if (a.plugins.allow_writable) o.run_args.push_back("--allow-writable-plugins");
    o.sbatch_args = a.sbatch;
    if (a.backend == "slurm") return submit_slurm(sweep, o);
    o.jobs = a.jobs > 0 ? a.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    const int failed = run_local(sweep, o);
    print_sweep_table(sweep);
    return failed == 0 ? 0 : kExitFailure;
  });
}

int cmd_sweep_status(const SweepArgs& a) {
  return reporting_errors([&] {
    print_sweep_table(sweep_named(a.file, sweep_overrides(a)));
    return 0;
  });
}

// One run of a sweep, its output appended to its log, its status file kept; resumes from
// the run's checkpoint when it has one.
int cmd_sweep_run_one(const SweepArgs& a, std::size_t index) {
  Sweep sweep;
  try {
    sweep = load_sweep(a.file, sweep_overrides(a));
    if (index >= sweep.runs.size())
      throw std::invalid_argument("run index " + std::to_string(index) + " is outside 0.." +
                                  std::to_string(sweep.runs.size() - 1));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return kExitUsage;
  }
  const SweepRun& r = sweep.runs[index];
  fs::create_directories(r.log.parent_path());
  std::FILE* log = std::fopen(r.log.c_str(), "a");
  if (!log) {
    std::fprintf(stderr, "error: cannot open the log %s\n", r.log.c_str());
    return kExitFailure;
  }
  std::fflush(stdout);
  std::fflush(stderr);
  dup2(fileno(log), 1);
  dup2(fileno(log), 2);
  std::fclose(log);
  const auto now = std::time(nullptr);
  std::printf("=== %s seed %lld, attempt at %s", r.label.c_str(), static_cast<long long>(r.seed), std::ctime(&now));
  write_status(r, RunState::running);
  int code = 0;
  if (fs::exists(r.dir / "manifest.resolved.toml") && latest_checkpoint(r.dir)) {
    code = cmd_resume({r.dir.string(), a.overrides, a.plugins});
  } else {
    // a run folder without a checkpoint holds nothing worth keeping: replaced
    code = run_manifest({sweep.base.string(), r.overrides, a.plugins, true}, true);
  }
  std::fflush(stdout);
  write_status(r, code == 0 ? RunState::done : RunState::failed, code);
  return code;
}

// Renders a run's policy; a run folder uses its newest readable checkpoint.
int cmd_render(const RenderArgs& a) {
  if (a.options.output.empty() && a.options.values.empty()) {
    std::fprintf(stderr, "error: nothing to write: give -o OUT.mp4|OUT.gif|OUT.png, --values VALUES.csv, or both\n");
    return kExitUsage;
  }
  try {
    if (!a.options.output.empty()) VideoWriter::format_of(a.options.output);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return kExitUsage;
  }
  std::optional<fs::path> checkpoint;
  fs::path dir = a.source;
  if (fs::is_regular_file(dir)) {
    checkpoint = dir;
    dir = dir.parent_path().parent_path();  // RUN_DIR/checkpoints/step-N.ckpt
  }
  const fs::path manifest = dir / "manifest.resolved.toml";
  if (!fs::exists(manifest)) {
    std::fprintf(stderr, "error: %s is not a run folder or a checkpoint in one (no manifest.resolved.toml)\n",
                 a.source.c_str());
    return kExitUsage;
  }
  if (!checkpoint) checkpoint = latest_checkpoint(dir);
  if (!checkpoint && a.options.policy != "random") {
    std::fprintf(stderr, "error: %s has no checkpoint yet (trainer.checkpoint_every); --policy random renders without one\n",
                 dir.c_str());
    return kExitFailure;
  }
  // rendering touches no replay and writes no checkpoint: allocate and check neither
  auto overrides = a.overrides;
  overrides.push_back("trainer.replay_capacity=1");
  overrides.push_back("trainer.checkpoint_every=0");
  int failed = 0;
  auto x = assemble(manifest, overrides, a.plugins, failed);
  if (!x) return failed;
  try {
    const RenderOptions& o = a.options;
    const RenderSummary s = render_episodes(*x, checkpoint, o);
    std::printf("render %s, policy %s%s%s", x->manifest.env.id.c_str(), o.policy.c_str(), checkpoint ? " from " : "",
                checkpoint ? checkpoint->filename().c_str() : "");
    if (!o.output.empty())
      std::printf(": %d frames of %dx%d -> %s (%.1f KiB)", s.frames, s.width, s.height, o.output.c_str(),
                  static_cast<double>(s.bytes) / 1024);
    if (!o.values.empty()) std::printf("%s values -> %s", o.output.empty() ? ":" : ",", o.values.c_str());
    std::printf("\n");
    for (std::size_t e = 0; e < s.returns.size(); ++e) {
      std::printf("  episode %zu  return %.1f", e, s.returns[e]);
      if (!std::isnan(s.success[e])) std::printf("  success %.0f", s.success[e]);
      for (std::size_t k = 0; k < x->spec.episode_measures.size(); ++k)
        std::printf("  %s %.4g", x->spec.episode_measures[k].c_str(), s.measures[e][k]);
      std::printf("\n");
      if (e < s.values.size()) {
        const EpisodeValues& v = s.values[e];
        std::printf("    first step: Q %.4g (its own greedy action %.4g), discounted return %.4g\n", v.q_first,
                    v.q_greedy_first, v.return_first);
        std::printf("    mean over the steps: Q %.4g (its own greedy action %.4g), discounted return %.4g\n", v.q_mean,
                    v.q_greedy_mean, v.return_mean);
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return kExitFailure;
  }
  return 0;
}

// Mean and +/- 1 std over seeds, one panel per task, one colour per method.
int cmd_plot(const ResultArgs& a) {
  const fs::path out = a.out;
  if (out.extension() != ".png" && out.extension() != ".svg") {
    std::fprintf(stderr, "error: -o %s: the figure must be a .png or an .svg\n", out.c_str());
    return kExitUsage;
  }
  return reporting_errors([&] {
    const auto runs = read_runs(a.runs);
    const auto curves = aggregate(runs, a.x, a.y, a.smooth);
    fs::path csv = out;
    csv.replace_extension(".csv");
    if (!out.parent_path().empty()) fs::create_directories(out.parent_path());
    write_curves_csv(curves, csv);
    draw_with_gnuplot(curves, fs::absolute(out), a.x, a.y);
    std::printf("%zu runs, %zu curves -> %s (data: %s)\n", runs.size(), curves.size(), out.c_str(), csv.c_str());
    return 0;
  });
}

// Episodes until the mean over seeds reaches each milestone (the paper's Table 1).
int cmd_table(const ResultArgs& a) {
  return reporting_errors([&] {
    const std::vector<double> milestones = a.milestones.empty() ? std::vector<double>{50, 100, 200, 300} : a.milestones;
    const auto table = milestone_table(read_runs(a.runs), a.y, milestones);
    std::printf("episodes until the mean %s over seeds reaches each milestone\n\n%-28s %-22s %5s", a.y.c_str(), "task",
                "method", "seeds");
    for (double m : milestones) std::printf(" %9g", m);
    std::printf("\n");
    for (const auto& row : table) {
      std::printf("%-28s %-22s %5d", row.task.c_str(), row.method.c_str(), row.seeds);
      for (double e : row.episodes) {
        if (e < 0) std::printf(" %9s", "never");
        else std::printf(" %9.0f", e);
      }
      std::printf("\n");
    }
    return 0;
  });
}

// A study's REPORT.md (report.h), made again from its run folders.
int cmd_report(const ResultArgs& a) {
  return reporting_errors([&] {
    ReportOptions o;
    o.out = a.out;
    o.milestones = a.milestones;
    o.x_column = a.x;
    o.smooth = a.smooth;
    const auto runs = read_runs(a.runs);
    const auto report = write_report(runs, o);
    const auto finished = std::count_if(runs.begin(), runs.end(), [](const RunRecord& r) { return r.finished(); });
    std::printf("%zu runs -> %s", static_cast<std::size_t>(finished), report.c_str());
    if (static_cast<std::size_t>(finished) < runs.size())
      std::printf(" (%zu not at their trainer.total_steps yet, left out)", runs.size() - static_cast<std::size_t>(finished));
    std::printf("\n");
    return 0;
  });
}

int cmd_plugins(const PluginOptions& plugins) {
  PluginLoader loader = load_plugins(as_paths(plugins.paths), plugins.allow_writable);
  for (const auto& p : loader.plugins()) {
    std::printf("plugin %s %s  (SDK %s)  %s\n", p->name.c_str(), p->version.c_str(), p->sdk_version.c_str(), p->path.c_str());
    for (const auto& e : p->components->entries()) {
      const auto dash = e.id.rfind("-v");
      const std::string version = dash == std::string::npos ? "" : e.id.substr(dash + 1);
      std::printf("  %-8s %-36s %-4s %s\n", component_kind_name(e.kind), e.id.c_str(), version.c_str(), e.summary.c_str());
      for (const auto& s : e.schema.specs())
        std::printf("      %-20s %-8s = %-14s %-16s %s\n", s.name.c_str(), param_type_name(s.type),
                    format_param_value(s.default_value).c_str(), range_text(s).c_str(), s.doc.c_str());
    }
    std::printf("\n");
  }
  if (loader.plugins().empty()) std::printf("no plugins found\n");
  for (const auto& f : loader.failures()) std::printf("problem: %s\n    %s\n", f.path.c_str(), f.reason.c_str());
  std::printf("searched:");
  auto folders = as_paths(plugins.paths);
  for (auto& p : PluginLoader::default_search_path()) folders.push_back(p);
  for (const auto& f : folders) std::printf(" %s", f.c_str());
  std::printf("\n");
  return 0;
}

int cmd_check(const CheckArgs& a) {
  Section overrides;
  try {
    overrides = parameter_overrides(a.overrides, "check");
  } catch (const ManifestError& e) {
    std::fprintf(stderr, "xplore check: %s\n", e.what());
    return kExitUsage;
  }
  PluginLoader loader = load_plugins(as_paths(a.plugins.paths), a.plugins.allow_writable);
  return run_check(a.target, loader, a.gtest_flags, overrides);
}

int cmd_version() {
  std::printf("%s", provenance_text().c_str());
  return 0;
}

int cmd_new(const NewArgs& a) {
  const fs::path dir = a.dir.empty() ? fs::path(a.name) : fs::path(a.dir);
  std::vector<fs::path> files;
  try {
    files = write_plugin_project(a.kind, a.name, dir);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "xplore new: %s\n", e.what());
    return kExitUsage;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "xplore new: %s\n", e.what());
    return kExitFailure;
  }
  std::printf("%s plugin %s (%s) -> %s\n", a.kind.c_str(), a.name.c_str(), new_component_id(a.kind, a.name).c_str(),
              dir.c_str());
  for (const auto& f : files) std::printf("  %s\n", f.c_str());
  // an installed kernel knows the prefix its SDK is in; a build tree's has none to offer
  const fs::path prefix = fs::read_symlink("/proc/self/exe").parent_path().parent_path();
  const bool installed = fs::exists(prefix / XPLORE_CMAKE_INSTALL_DIR / "xploreConfig.cmake");
  const std::string prefix_arg = installed ? prefix.string() : "PREFIX (where `cmake --install build --prefix PREFIX` put the SDK)";
  std::printf("\nnext:\n  cmake -S %s -B %s/build -DCMAKE_PREFIX_PATH=%s\n  cmake --build %s/build\n"
              "  xplore check %s/build/xplore_%s.so\n  xplore run %s/%s.toml --plugin-path %s/build\n",
              dir.c_str(), dir.c_str(), prefix_arg.c_str(), dir.c_str(), dir.c_str(), a.name.c_str(), dir.c_str(),
              a.name.c_str(), dir.c_str());
  return 0;
}

}  // namespace xplore::kernel
