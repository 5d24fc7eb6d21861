// SPDX-License-Identifier: MIT
// The `xplore` command: run, plugins, check.
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <sstream>
#include <cstring>
#include <ctime>
#include <fstream>
#include <thread>
#include <unistd.h>
#include <filesystem>
#include <string>
#include <vector>

#include "check.h"
#include "plot.h"
#include "render.h"
#include "report.h"
#include "sweep.h"
#include "sweep_runner.h"
#include "run_reader.h"
#include "experiment.h"
#include "loader.h"
#include "manifest.h"
#include "provenance.h"
#include "xplore/nn/isa.h"
#include "run_store.h"
#include "trainer.h"
#include "video_writer.h"
#include "xplore/version.h"

namespace fs = std::filesystem;
using namespace xplore;
using namespace xplore::kernel;

namespace {

constexpr int kExitFailure = 1;  // a run or a check failed
constexpr int kExitUsage = 2;    // bad command line or manifest

const char* kUsage = R"(usage: xplore COMMAND [ARGS]

commands:
  run MANIFEST [--set SECTION.KEY=VALUE]... [--force]
                          train the experiment a manifest describes; the run folder is
                          <run.output>/<run.name>/seed<run.seed>
  resume RUN_DIR          continue a run from its newest checkpoint (trainer.checkpoint_every)
  plot RUN_DIRS... -o FIG.png|FIG.svg [--x step] [--y eval_return] [--smooth 1]
                          mean and +/- 1 std over seeds (Gaussian-smoothed, sigma in
                          points), a panel per task, a colour per method; FIG.csv beside
  table RUN_DIRS... [--y eval_return] [--milestones 50,100,200,300]
                          episodes until the mean over seeds reaches each milestone
  report RUN_DIRS... -o REPORT_DIR [--milestones 50,100,200,300] [--x env_steps] [--smooth 1]
                          a study's REPORT.md from its run folders: figure and CSV, final
                          and best results over seeds, milestones, settings, provenance
                          (REPORT_DIR/notes.md, if there, is appended)
  render RUN_DIR|CHECKPOINT -o OUT.mp4|OUT.gif|OUT.png [--policy learner] [--episodes 1]
         [--steps N] [--size 480x360] [--fps 20] [--every 1] [--frames 8]
                          play a run's evaluation episodes (newest checkpoint of RUN_DIR,
                          the same seeds as its evaluation) and draw them offscreen: an
                          H.264 video (needs ffmpeg), a GIF, or a PNG strip of --frames
                          frames; --policy also takes an explorer's policy (qx) or random
  sweep SWEEP.toml [--jobs N] [--backend local|slurm] [--sbatch OPTION]... [--output DIR]
         [--seeds 1,2] [--set SECTION.KEY=VALUE]...
                          every run of a sweep (variants x grid x seeds, see sweep.h):
                          N local processes at once (default: one per core), or one
                          Slurm job array; submitting again skips done runs and resumes
                          interrupted ones from their checkpoints
  sweep status SWEEP.toml|SWEEP_DIR
                          runs done, running, interrupted, failed; outcomes per variant
  plugins                 list every plugin and component with its parameters
  check ID_OR_PLUGIN_FILE [--set KEY=VALUE]... [GTEST_FLAGS]
                          run the conformance suites on one component or on every
                          component of a plugin file, at its defaults or the --set values
  version                 print the kernel and SDK versions

options for every command:
  --plugin-path DIR       look for plugins in DIR first (repeatable); XPLORE_PLUGIN_PATH
                          and the install folder are searched after it
  --allow-writable-plugins
                          load plugins from world-writable files or folders (refused
                          otherwise: anyone could change the code they hold)
)";

struct CommandLine {
  std::string command;
  std::vector<std::string> positional, overrides, plugin_paths, passthrough, sbatch_args;
  std::map<std::string, std::string> options;  // -o, --x, --y, --smooth, --milestones
  bool force = false;
  bool allow_writable_plugins = false;
};

CommandLine parse(int argc, char** argv) {
  CommandLine cl;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* flag) {
      if (i + 1 >= argc) throw std::invalid_argument(std::string(flag) + " needs a value");
      return std::string(argv[++i]);
    };
    if (a == "--set") cl.overrides.push_back(value("--set"));
    else if (a.rfind("--set=", 0) == 0) cl.overrides.push_back(a.substr(6));
    else if (a == "--plugin-path") cl.plugin_paths.push_back(value("--plugin-path"));
    else if (a == "--force") cl.force = true;
    else if (a == "--allow-writable-plugins") cl.allow_writable_plugins = true;
    else if (a == "--sbatch") cl.sbatch_args.push_back(value("--sbatch"));
    else if (a == "-o" || a == "--x" || a == "--y" || a == "--smooth" || a == "--milestones" || a == "--policy" ||
             a == "--episodes" || a == "--steps" || a == "--size" || a == "--fps" || a == "--every" || a == "--frames" ||
             a == "--jobs" || a == "--backend" || a == "--output" || a == "--seeds")
      cl.options[a] = value(a.c_str());
    else if (a == "-h" || a == "--help") cl.command = "help";
    else if (a.rfind("--gtest", 0) == 0) cl.passthrough.push_back(a);
    else if (a.rfind("--", 0) == 0) throw std::invalid_argument("unknown option " + a);
    else if (cl.command.empty()) cl.command = a;
    else cl.positional.push_back(a);
  }
  return cl;
}

void report_failures(const PluginLoader& loader) {
  for (const auto& f : loader.failures())
    std::fprintf(stderr, "warning: plugin %s not loaded: %s\n", f.path.c_str(), f.reason.c_str());
}

PluginLoader load_plugins(const std::vector<fs::path>& first, bool allow_writable) {
  PluginLoader loader;
  loader.set_allow_writable(allow_writable);
  std::vector<fs::path> folders = first;
  for (auto& p : PluginLoader::default_search_path()) folders.push_back(p);
  loader.load_folders(folders);
  return loader;
}

std::vector<fs::path> as_paths(const std::vector<std::string>& v) { return {v.begin(), v.end()}; }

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

// Loads a manifest (with the command line's overrides) and its plugins and assembles the
// experiment. On failure prints the error and returns null with `exit_code` set: usage
// for a manifest problem, failure for anything else. The experiment's components keep
// their plugins loaded, so the loader need not outlive this call.
std::unique_ptr<Experiment> assemble(const fs::path& manifest, const CommandLine& cl, int& exit_code) {
  try {
    Manifest m = load_manifest(manifest, cl.overrides);
    auto first = as_paths(cl.plugin_paths);
    first.insert(first.end(), m.plugin_paths.begin(), m.plugin_paths.end());
    PluginLoader loader = load_plugins(first, cl.allow_writable_plugins);
    report_failures(loader);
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

// Trains the experiment of a manifest (with cl's overrides); a sweep file is refused
// unless `sweep_run` (it is then the base of one of its runs).
int run_manifest(const fs::path& manifest, const CommandLine& cl, bool sweep_run) {
  if (!sweep_run) {
    try {
      if (load_manifest(manifest, cl.overrides).is_sweep) {
        std::fprintf(stderr, "error: %s is a sweep (it has a [sweep] table): run it with `xplore sweep %s`\n",
                     manifest.c_str(), manifest.c_str());
        return kExitUsage;
      }
    } catch (const ManifestError&) {
      // assemble reports it
    }
  }
  int failed = 0;
  auto x = assemble(manifest, cl, failed);
  if (!x) return failed;

  const fs::path dir = x->run.output / x->run.name / ("seed" + std::to_string(x->run.seed));
  try {
    RunStore store(dir, cl.force ? RunStore::Mode::replace : RunStore::Mode::create);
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

int cmd_run(const CommandLine& cl) {
  if (cl.positional.size() != 1) {
    std::fprintf(stderr, "usage: xplore run MANIFEST [--set SECTION.KEY=VALUE]... [--force]\n");
    return kExitUsage;
  }
  return run_manifest(cl.positional[0], cl, false);
}

// Continues a run from its newest readable checkpoint, with the manifest it was started with.
int resume_dir(const fs::path& dir, const CommandLine& cl) {
  const fs::path manifest = dir / "manifest.resolved.toml";
  if (!fs::exists(manifest)) {
    std::fprintf(stderr, "error: %s is not a run folder (no manifest.resolved.toml)\n", dir.c_str());
    return kExitUsage;
  }
  int failed = 0;
  auto x = assemble(manifest, cl, failed);
  if (!x) return failed;
  try {
    const auto checkpoint = latest_checkpoint(dir);
    std::int64_t from = 0;
    std::unique_ptr<RunStore> store;
    std::unique_ptr<Trainer> trainer;
    if (checkpoint) {
      from = checkpoint_step(*checkpoint);
      store = std::make_unique<RunStore>(dir, RunStore::Mode::resume, from);
      trainer = std::make_unique<Trainer>(*x, *store);
      trainer->restore(*checkpoint);
      std::printf("resume %s from %s (step %lld)\n", dir.c_str(), checkpoint->filename().c_str(), static_cast<long long>(from));
    } else {
      store = std::make_unique<RunStore>(dir, RunStore::Mode::resume, 0);
      trainer = std::make_unique<Trainer>(*x, *store);
      std::printf("resume %s: no checkpoint yet, starting from step 0\n", dir.c_str());
    }
    log_session(*store, "resume from step " + std::to_string(from));
    {  // the plugins this session loaded, after those of the earlier sessions
      std::ifstream earlier(dir / "plugins.txt");
      std::string record((std::istreambuf_iterator<char>(earlier)), std::istreambuf_iterator<char>());
      record += "# resumed at step " + std::to_string(from) + "\n" + x->plugin_record();
      store->write_file("plugins.txt", record);
    }
    std::fflush(stdout);
    print_summary(trainer->run(), dir);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "\nerror: %s\n", e.what());
    return kExitFailure;
  }
  return 0;
}

// An integer option, or its default; throws std::invalid_argument naming the option.
int int_option(const CommandLine& cl, const std::string& flag, int fallback) {
  const auto it = cl.options.find(flag);
  if (it == cl.options.end()) return fallback;
  std::size_t used = 0;
  int v = 0;
  try {
    v = std::stoi(it->second, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != it->second.size()) throw std::invalid_argument(flag + " expects an integer, got '" + it->second + "'");
  return v;
}

// A finite number read whole from `text`; throws std::invalid_argument naming the option.
double parse_real(const std::string& flag, const std::string& text) {
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || !std::isfinite(v))
    throw std::invalid_argument(flag + " expects a number, got '" + text + "'");
  return v;
}

// A real option, or its default.
double real_option(const CommandLine& cl, const std::string& flag, double fallback) {
  const auto it = cl.options.find(flag);
  return it == cl.options.end() ? fallback : parse_real(flag, it->second);
}

// A comma-separated list of numbers, e.g. --milestones 50,100.
std::vector<double> number_list(const CommandLine& cl, const std::string& flag) {
  std::vector<double> out;
  std::stringstream in(cl.options.at(flag));
  for (std::string m; std::getline(in, m, ',');) out.push_back(parse_real(flag, m));
  if (out.empty()) throw std::invalid_argument(flag + " expects a comma-separated list of numbers");
  return out;
}

int cmd_resume(const CommandLine& cl) {
  if (cl.positional.size() != 1) {
    std::fprintf(stderr, "usage: xplore resume RUN_DIR\n");
    return kExitUsage;
  }
  return resume_dir(cl.positional[0], cl);
}

// `xplore sweep run-one FILE INDEX`: one run of a sweep, its output appended to its log,
// its status file kept; resumes from the run's checkpoint when it has one.
int sweep_run_one(const Sweep& sweep, std::size_t index, const CommandLine& cl) {
  const SweepRun& r = sweep.runs.at(index);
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
    code = resume_dir(r.dir, cl);
  } else {
    CommandLine one = cl;
    one.overrides = r.overrides;
    one.force = true;  // a run folder without a checkpoint holds nothing worth keeping
    code = run_manifest(sweep.base, one, true);
  }
  std::fflush(stdout);
  write_status(r, code == 0 ? RunState::done : RunState::failed, code);
  return code;
}

// --output, --seeds and --set of a sweep command.
SweepOverrides sweep_overrides(const CommandLine& cl) {
  SweepOverrides o;
  // a path typed on the command line is relative to the working folder (a sweep file's
  // own output = "..." is relative to the file)
  if (cl.options.count("--output")) o.output = fs::absolute(cl.options.at("--output"));
  if (cl.options.count("--seeds")) {
    std::stringstream list(cl.options.at("--seeds"));
    for (std::string item; std::getline(list, item, ',');) {
      std::size_t used = 0;
      long long seed = -1;
      try {
        seed = std::stoll(item, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != item.size() || seed < 0)
        throw std::invalid_argument("--seeds expects a list like 1,2,3, got '" + cl.options.at("--seeds") + "'");
      o.seeds.push_back(seed);
    }
  }
  o.settings = cl.overrides;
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

int cmd_sweep(const CommandLine& cl) {
  const char* usage = "usage: xplore sweep SWEEP.toml [--jobs N] [--backend local|slurm] [--sbatch OPTION]... [--output DIR]\n"
                      "                    [--seeds 1,2] [--set SECTION.KEY=VALUE]...\n"
                      "       xplore sweep status SWEEP.toml|SWEEP_DIR\n"
                      "       xplore sweep run-one SWEEP.toml INDEX\n";
  const auto& p = cl.positional;
  try {
    if (p.size() == 2 && p[0] == "status") {
      print_sweep_table(sweep_named(p[1], sweep_overrides(cl)));
      return 0;
    }
    if (p.size() == 3 && p[0] == "run-one") {
      const Sweep sweep = load_sweep(p[1], sweep_overrides(cl));
      const int index = std::stoi(p[2]);
      if (index < 0 || static_cast<std::size_t>(index) >= sweep.runs.size())
        throw std::invalid_argument("run index " + p[2] + " is outside 0.." + std::to_string(sweep.runs.size() - 1));
      return sweep_run_one(sweep, static_cast<std::size_t>(index), cl);
    }
    if (p.size() != 1) {
      std::fprintf(stderr, "%s", usage);
      return kExitUsage;
    }
    const Sweep sweep = load_sweep(p[0], sweep_overrides(cl));
    // every run's manifest must load before any starts
    for (const auto& r : sweep.runs) load_manifest(sweep.base, r.overrides);
    fs::create_directories(sweep.dir);
    std::ofstream(sweep.dir / "sweep_file") << fs::absolute(sweep.file).string() << "\n";
    SweepOptions o;
    o.xplore = fs::read_symlink("/proc/self/exe");
    for (const auto& path : cl.plugin_paths) o.run_args.insert(o.run_args.end(), {"--plugin-path", fs::absolute(path).string()});
    for (const auto& set : cl.overrides) o.run_args.insert(o.run_args.end(), {"--set", set});
    if (cl.options.count("--seeds")) o.run_args.insert(o.run_args.end(), {"--seeds", cl.options.at("--seeds")});
    if (cl.allow_writable_plugins) o.run_args.push_back("--allow-writable-plugins");
    o.sbatch_args = cl.sbatch_args;
    const std::string backend = cl.options.count("--backend") ? cl.options.at("--backend") : "local";
    if (backend == "slurm") return submit_slurm(sweep, o);
    if (backend != "local") throw std::invalid_argument("--backend is local or slurm, got '" + backend + "'");
    const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
    o.jobs = int_option(cl, "--jobs", static_cast<int>(cores));
    if (o.jobs < 1) throw std::invalid_argument("--jobs must be at least 1");
    const int failed = run_local(sweep, o);
    print_sweep_table(sweep);
    return failed == 0 ? 0 : kExitFailure;
  } catch (const ManifestError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return kExitUsage;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n%s", e.what(), usage);
    return kExitFailure;
  }
}

// Renders a run's policy; RUN_DIR uses its newest readable checkpoint.
int cmd_render(const CommandLine& cl) {
  const char* usage = "usage: xplore render RUN_DIR|CHECKPOINT -o OUT.mp4|OUT.gif|OUT.png [--policy NAME] "
                      "[--episodes N] [--steps N] [--size WxH] [--fps N] [--every N] [--frames N]\n";
  if (cl.positional.size() != 1 || !cl.options.count("-o")) {
    std::fprintf(stderr, "%s", usage);
    return kExitUsage;
  }
  RenderOptions o;
  std::optional<fs::path> checkpoint;
  fs::path dir = cl.positional[0];
  try {
    o.output = cl.options.at("-o");
    VideoWriter::format_of(o.output);
    if (cl.options.count("--policy")) o.policy = cl.options.at("--policy");
    o.episodes = int_option(cl, "--episodes", o.episodes);
    o.max_steps = int_option(cl, "--steps", o.max_steps);
    o.fps = int_option(cl, "--fps", o.fps);
    o.every = int_option(cl, "--every", o.every);
    o.strip_frames = int_option(cl, "--frames", o.strip_frames);
    if (cl.options.count("--size")) {
      const std::string size = cl.options.at("--size");
      const auto x = size.find('x');
      int w = 0, h = 0;
      if (x == std::string::npos || std::sscanf(size.c_str(), "%dx%d", &w, &h) != 2 || w < 16 || h < 16 || w > 4096 || h > 4096)
        throw std::invalid_argument("--size expects WIDTHxHEIGHT between 16 and 4096, got '" + size + "'");
      o.width = w;
      o.height = h;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n%s", e.what(), usage);
    return kExitUsage;
  }
  if (fs::is_regular_file(dir)) {
    checkpoint = dir;
    dir = dir.parent_path().parent_path();  // RUN_DIR/checkpoints/step-N.ckpt
  }
  const fs::path manifest = dir / "manifest.resolved.toml";
  if (!fs::exists(manifest)) {
    std::fprintf(stderr, "error: %s is not a run folder or a checkpoint in one (no manifest.resolved.toml)\n",
                 cl.positional[0].c_str());
    return kExitUsage;
  }
  if (!checkpoint) checkpoint = latest_checkpoint(dir);
  if (!checkpoint && o.policy != "random") {
    std::fprintf(stderr, "error: %s has no checkpoint yet (trainer.checkpoint_every); --policy random renders without one\n",
                 dir.c_str());
    return kExitFailure;
  }
  // rendering touches no replay and writes no checkpoint: allocate and check neither
  CommandLine rc = cl;
  rc.overrides.push_back("trainer.replay_capacity=1");
  rc.overrides.push_back("trainer.checkpoint_every=0");
  int failed = 0;
  auto x = assemble(manifest, rc, failed);
  if (!x) return failed;
  try {
    const RenderSummary s = render_episodes(*x, checkpoint, o);
    std::printf("render %s, policy %s%s%s: %d frames of %dx%d -> %s (%.1f KiB)\n", x->manifest.env.id.c_str(),
                o.policy.c_str(), checkpoint ? " from " : "", checkpoint ? checkpoint->filename().c_str() : "", s.frames,
                s.width, s.height, o.output.c_str(), static_cast<double>(s.bytes) / 1024);
    for (std::size_t e = 0; e < s.returns.size(); ++e) {
      std::printf("  episode %zu  return %.1f", e, s.returns[e]);
      if (!std::isnan(s.success[e])) std::printf("  success %.0f", s.success[e]);
      std::printf("\n");
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return kExitFailure;
  }
  return 0;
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

int cmd_plugins(const CommandLine& cl) {
  PluginLoader loader = load_plugins(as_paths(cl.plugin_paths), cl.allow_writable_plugins);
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
  auto folders = as_paths(cl.plugin_paths);
  for (auto& p : PluginLoader::default_search_path()) folders.push_back(p);
  for (const auto& f : folders) std::printf(" %s", f.c_str());
  std::printf("\n");
  return 0;
}

std::string option(const CommandLine& cl, const std::string& name, const std::string& fallback) {
  auto it = cl.options.find(name);
  return it == cl.options.end() ? fallback : it->second;
}

std::vector<RunRecord> read_runs(const CommandLine& cl) {
  std::vector<RunRecord> runs;
  for (const auto& dir : find_runs(cl.positional)) runs.push_back(read_run(dir));
  return runs;
}

// Mean and +/- 1 std over seeds, one panel per task, one colour per method.
int cmd_plot(const CommandLine& cl) {
  if (cl.positional.empty() || !cl.options.count("-o")) {
    std::fprintf(stderr, "usage: xplore plot RUN_DIRS... -o FIG.png|FIG.svg [--x step] [--y eval_return] [--smooth 1]\n");
    return kExitUsage;
  }
  try {
    const fs::path out = cl.options.at("-o");
    if (out.extension() != ".png" && out.extension() != ".svg")
      throw std::invalid_argument("-o " + out.string() + ": the figure must be a .png or an .svg");
    const auto runs = read_runs(cl);
    const std::string x = option(cl, "--x", "step"), y = option(cl, "--y", "eval_return");
    const auto curves = aggregate(runs, x, y, real_option(cl, "--smooth", 1.0));
    fs::path csv = out;
    csv.replace_extension(".csv");
    if (!out.parent_path().empty()) fs::create_directories(out.parent_path());
    write_curves_csv(curves, csv);
    draw_with_gnuplot(curves, fs::absolute(out), x, y);
    std::printf("%zu runs, %zu curves -> %s (data: %s)\n", runs.size(), curves.size(), out.c_str(), csv.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return kExitFailure;
  }
  return 0;
}

// Episodes until the mean over seeds reaches each milestone (the paper's Table 1).
int cmd_table(const CommandLine& cl) {
  if (cl.positional.empty()) {
    std::fprintf(stderr, "usage: xplore table RUN_DIRS... [--y eval_return] [--milestones 50,100,200,300]\n");
    return kExitUsage;
  }
  try {
    const std::vector<double> milestones =
        cl.options.count("--milestones") ? number_list(cl, "--milestones") : std::vector<double>{50, 100, 200, 300};
    const std::string y = option(cl, "--y", "eval_return");
    const auto table = milestone_table(read_runs(cl), y, milestones);
    std::printf("episodes until the mean %s over seeds reaches each milestone\n\n%-28s %-22s %5s", y.c_str(), "task",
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
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return kExitFailure;
  }
  return 0;
}

// A study's REPORT.md (report.h), made again from its run folders.
int cmd_report(const CommandLine& cl) {
  if (cl.positional.empty() || !cl.options.count("-o")) {
    std::fprintf(stderr,
                 "usage: xplore report RUN_DIRS... -o REPORT_DIR [--milestones 50,100,200,300] [--x env_steps] "
                 "[--smooth 1]\n");
    return kExitUsage;
  }
  ReportOptions o;
  try {
    o.out = cl.options.at("-o");
    if (cl.options.count("--milestones")) o.milestones = number_list(cl, "--milestones");
    o.x_column = option(cl, "--x", "env_steps");
    o.smooth = real_option(cl, "--smooth", 1.0);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "xplore report: %s\n", e.what());
    return kExitUsage;
  }
  try {
    const auto runs = read_runs(cl);
    const auto report = write_report(runs, o);
    std::printf("%zu runs -> %s\n", runs.size(), report.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return kExitFailure;
  }
  return 0;
}

int cmd_check(const CommandLine& cl) {
  if (cl.positional.size() != 1) {
    std::fprintf(stderr, "usage: xplore check ID_OR_PLUGIN_FILE [--set KEY=VALUE]... [GTEST_FLAGS]\n");
    return kExitUsage;
  }
  Section overrides;
  try {
    overrides = parameter_overrides(cl.overrides, "check");
  } catch (const ManifestError& e) {
    std::fprintf(stderr, "xplore check: %s\n", e.what());
    return kExitUsage;
  }
  PluginLoader loader = load_plugins(as_paths(cl.plugin_paths), cl.allow_writable_plugins);
  return run_check(cl.positional[0], loader, cl.passthrough, overrides);
}

}  // namespace

int main(int argc, char** argv) {
  CommandLine cl;
  try {
    cl = parse(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "xplore: %s\n%s", e.what(), kUsage);
    return kExitUsage;
  }
  // the kernels' instruction set, chosen once for the process: a bad XPLORE_ISA stops here,
  // before any run starts
  try {
    nn::active_isa();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "xplore: %s\n", e.what());
    return kExitUsage;
  }
  if (cl.command == "run") return cmd_run(cl);
  if (cl.command == "resume") return cmd_resume(cl);
  if (cl.command == "plugins") return cmd_plugins(cl);
  if (cl.command == "plot") return cmd_plot(cl);
  if (cl.command == "table") return cmd_table(cl);
  if (cl.command == "report") return cmd_report(cl);
  if (cl.command == "check") return cmd_check(cl);
  if (cl.command == "render") return cmd_render(cl);
  if (cl.command == "sweep") return cmd_sweep(cl);
  if (cl.command == "version") {
    std::printf("%s", provenance_text().c_str());
    return 0;
  }
  if (cl.command == "help" || cl.command.empty()) {
    std::printf("%s", kUsage);
    return cl.command.empty() ? kExitUsage : 0;
  }
  std::fprintf(stderr, "xplore: unknown command '%s'\n%s", cl.command.c_str(), kUsage);
  return kExitUsage;
}
