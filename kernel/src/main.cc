// SPDX-License-Identifier: MIT
// The `xplore` command line, on CLI11: every command with its own options and help
// (`xplore COMMAND --help`), every value checked for its form before anything runs, and
// an unknown option refused with exit 2 and the nearest name the command has.
#include <CLI/CLI.hpp>

#include <cerrno>
#include <cmath>
#include <limits>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "commands.h"
#include "new_plugin.h"
#include "suggest.h"
#include "xplore/nn/isa.h"

using namespace xplore;
using namespace xplore::kernel;

namespace {

// a finite number in [low, high], read whole (CLI11's own conversion takes "nan" and "inf")
CLI::Validator number(double low = -std::numeric_limits<double>::max(), double high = std::numeric_limits<double>::max()) {
  return CLI::Validator(
      [low, high](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (text.empty() || *end != '\0' || !std::isfinite(v)) return "expects a finite number, got '" + text + "'";
        if (v < low || v > high) {
          char range[64];
          std::snprintf(range, sizeof range, "from %g to %g", low, high);
          return "expects a number " + std::string(range) + ", got '" + text + "'";
        }
        return "";
      },
      "");
}

// a whole number in [low, high], read whole
CLI::Validator whole_number(long long low, long long high = std::numeric_limits<long long>::max()) {
  return CLI::Validator(
      [low, high](std::string& text) -> std::string {
        char* end = nullptr;
        errno = 0;
        const long long v = std::strtoll(text.c_str(), &end, 10);
        if (text.empty() || *end != '\0' || errno == ERANGE || v < low || v > high)
          return "expects a whole number from " + std::to_string(low) +
                 (high == std::numeric_limits<long long>::max() ? " up" : " to " + std::to_string(high)) + ", got '" + text + "'";
        return "";
      },
      "");
}

void add_plugin_options(CLI::App& cmd, PluginOptions& o) {
  cmd.add_option("--plugin-path", o.paths,
                 "look for plugins in DIR first (repeatable); XPLORE_PLUGIN_PATH and the install folder are "
                 "searched after it")
      ->type_name("DIR")
      ->allow_extra_args(false);
  cmd.add_flag("--allow-writable-plugins", o.allow_writable,
               "load plugins from world-writable files or folders (refused otherwise: anyone could change the code "
               "they hold)");
}

void add_overrides(CLI::App& cmd, std::vector<std::string>& overrides, const char* what,
                   const char* form = "SECTION.KEY=VALUE") {
  cmd.add_option("--set", overrides, what)->type_name(form)->allow_extra_args(false);
}

// --output, --seeds, --variants and --set of every sweep command, and the plugins its runs load
void add_sweep_options(CLI::App& cmd, SweepArgs& a) {
  cmd.add_option("--output", a.output, "the sweep folder's parent, in place of the file's sweep.output")->type_name("DIR");
  cmd.add_option("--seeds", a.seeds, "these seeds, in place of the file's sweep.seeds")
      ->type_name("1,2,...")
      ->delimiter(',')
      ->allow_extra_args(false)
      ->check(whole_number(0));
  cmd.add_option("--variants", a.variants, "only these of the file's sweep.variants, in the file's order")
      ->type_name("NAME,...")
      ->delimiter(',')
      ->allow_extra_args(false);
  add_overrides(cmd, a.overrides, "a setting for every run, after the variants' (repeatable)");
  add_plugin_options(cmd, a.plugins);
}

// Every option name a command takes, for the nearest-name suggestion.
std::vector<std::string> option_names(const CLI::App& cmd) {
  std::vector<std::string> names;
  for (const CLI::Option* o : cmd.get_options()) {
    for (const auto& l : o->get_lnames()) names.push_back("--" + l);
    for (const auto& s : o->get_snames()) names.push_back("-" + s);
  }
  return names;
}

// The deepest command the parse reached (the app itself when it reached none).
const CLI::App* reached(const CLI::App& app) {
  for (const CLI::App* sub : app.get_subcommands())
    if (sub->parsed()) return reached(*sub);
  return &app;
}

// An unknown command, option or argument, as the user meets it: which command, what was
// typed, the nearest name the command has, and where its help is.
int unknown_argument(const CLI::App& app, const CLI::App& cmd, const std::string& arg) {
  const std::string name = &cmd == &app ? "xplore" : "xplore " + cmd.get_name();
  if (&cmd == &app && arg.rfind("-", 0) == 0) {
    std::fprintf(stderr, "xplore: unknown option %s (a command's options go after it: xplore COMMAND --help)\n",
                 arg.substr(0, arg.find('=')).c_str());
  } else if (&cmd == &app) {
    std::vector<std::string> commands;
    for (const CLI::App* sub : app.get_subcommands({})) commands.push_back(sub->get_name());
    std::fprintf(stderr, "xplore: unknown command '%s'%s\n", arg.c_str(), did_you_mean(arg, commands).c_str());
  } else if (arg.rfind("-", 0) == 0) {
    const std::string flag = arg.substr(0, arg.find('='));
    std::fprintf(stderr, "%s: unknown option %s%s\n", name.c_str(), flag.c_str(), did_you_mean(flag, option_names(cmd)).c_str());
  } else {
    std::fprintf(stderr, "%s: unexpected argument '%s'\n", name.c_str(), arg.c_str());
  }
  std::fprintf(stderr, "run '%s --help' for its arguments and options\n", name.c_str());
  return kExitUsage;
}

// Any other usage error: the command, CLI11's word for what was wrong, and the help.
int usage_error(const CLI::App& app, const std::string& what) {
  const CLI::App& cmd = *reached(app);
  // the unknown argument, where the command or (typed before it) the app itself kept it
  for (const CLI::App* at = &cmd; at; at = at->get_parent())
    if (const auto extras = at->remaining(); !extras.empty()) return unknown_argument(app, *at, extras.front());
  const std::string name = &cmd == &app ? "xplore" : "xplore " + cmd.get_name();
  std::fprintf(stderr, "%s: %s\nrun '%s --help' for its arguments and options\n", name.c_str(), what.c_str(), name.c_str());
  return kExitUsage;
}

// `--sbatch --partition=gpu`: sbatch's own options start with a dash, which CLI11 would
// read as an option of ours; joined into --sbatch=--partition=gpu first.
std::vector<std::string> joined_sbatch_values(int argc, char** argv) {
  std::vector<std::string> args;
  for (int i = argc - 1; i >= 1; --i) args.push_back(argv[i]);  // CLI11 takes them reversed
  for (std::size_t i = args.size(); i-- > 1;) {
    if (args[i] == "--sbatch") {
      args[i] += "=" + args[i - 1];
      args.erase(args.begin() + static_cast<std::ptrdiff_t>(i - 1));
    }
  }
  return args;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Xplore: exploration research in deep RL, from plugins composed by TOML manifests.", "xplore"};
  app.require_subcommand(1);
  app.footer(
      "Run 'xplore COMMAND --help' for a command's arguments and options.\n"
      "Environment: XPLORE_PLUGIN_PATH (colon-separated plugin folders, searched after --plugin-path),\n"
      "XPLORE_ISA=avx512|avx2|baseline (the kernels' instruction set; the best the CPU has by default).");

  RunArgs run;
  auto* run_cmd = app.add_subcommand("run", "train the experiment a manifest describes; the run folder is "
                                            "<run.output>/<run.name>/seed<run.seed>");
  run_cmd->add_option("MANIFEST", run.manifest, "the experiment's manifest (a .toml file)")->required();
  add_overrides(*run_cmd, run.overrides, "a manifest setting, after the file's (repeatable)");
  run_cmd->add_flag("--force", run.force, "replace a run folder that exists");
  add_plugin_options(*run_cmd, run.plugins);

  ResumeArgs resume;
  auto* resume_cmd = app.add_subcommand("resume", "continue a run from its newest checkpoint (trainer.checkpoint_every)");
  resume_cmd->add_option("RUN_DIR", resume.run_dir, "the run's folder")->required();
  add_overrides(*resume_cmd, resume.overrides, "a manifest setting, after the run's (repeatable)");
  add_plugin_options(*resume_cmd, resume.plugins);

  SweepArgs sweep;
  auto* sweep_cmd = app.add_subcommand(
      "sweep",
      "every run of a sweep (variants x grid x seeds): N local processes at once, or one Slurm job array; "
      "submitting again skips done runs and resumes interrupted ones from their checkpoints");
  sweep_cmd->require_subcommand(0, 1);
  sweep_cmd->add_option("SWEEP", sweep.file, "the sweep file (a .toml file with a [sweep] table)");
  sweep_cmd->add_option("--jobs", sweep.jobs, "local processes at once (default: one per core)")->check(whole_number(1));
  sweep_cmd->add_option("--backend", sweep.backend, "local processes or a Slurm job array")
      ->check(CLI::IsMember({"local", "slurm"}))
      ->capture_default_str();
  sweep_cmd->add_option("--sbatch", sweep.sbatch, "an sbatch option for the job array, e.g. --sbatch --partition=gpu (repeatable)")
      ->type_name("OPTION")
      ->allow_extra_args(false);
  add_sweep_options(*sweep_cmd, sweep);
  auto* status_cmd = sweep_cmd->add_subcommand("status", "runs done, running, interrupted, failed; outcomes per variant");
  status_cmd->add_option("SWEEP", sweep.file, "the sweep file or its folder")->required();
  add_sweep_options(*status_cmd, sweep);
  std::size_t run_index = 0;
  auto* run_one_cmd = sweep_cmd->add_subcommand("run-one", "one run of a sweep, as its processes and Slurm tasks run it");
  run_one_cmd->group("");  // not for typing: left out of the help
  run_one_cmd->add_option("SWEEP", sweep.file, "the sweep file")->required();
  run_one_cmd->add_option("INDEX", run_index, "the run's index in the sweep")->required();
  add_sweep_options(*run_one_cmd, sweep);

  ResultArgs plot;
  auto* plot_cmd = app.add_subcommand("plot", "mean and +/- 1 std over seeds (Gaussian-smoothed), a panel per task, "
                                              "a colour per method; FIG.csv beside");
  plot_cmd->add_option("RUN_DIRS", plot.runs, "run folders, or folders holding them")->required();
  plot_cmd->add_option("-o", plot.out, "the figure")->type_name("FIG.png|FIG.svg")->required();
  plot_cmd->add_option("--x", plot.x, "the metrics.csv column along x")->capture_default_str();
  plot_cmd->add_option("--y", plot.y, "the metrics.csv column along y")->capture_default_str();
  plot_cmd->add_option("--smooth", plot.smooth, "the Gaussian's sigma, in evaluation points")
      ->check(number(0, 1000))
      ->capture_default_str();

  ResultArgs table;
  auto* table_cmd = app.add_subcommand("table", "episodes until the mean over seeds reaches each milestone");
  table_cmd->add_option("RUN_DIRS", table.runs, "run folders, or folders holding them")->required();
  table_cmd->add_option("--y", table.y, "the metrics.csv column")->capture_default_str();
  table_cmd->add_option("--milestones", table.milestones, "the returns to reach (default 50,100,200,300)")
      ->type_name("50,100,...")
      ->delimiter(',')
      ->allow_extra_args(false)
      ->check(number());

  ResultArgs report;
  report.x = "env_steps";
  auto* report_cmd = app.add_subcommand(
      "report", "a study's REPORT.md from its run folders: figure and CSV, final and best results over seeds, "
                "milestones, settings, provenance (REPORT_DIR/notes.md, if there, is appended)");
  report_cmd->add_option("RUN_DIRS", report.runs, "run folders, or folders holding them")->required();
  report_cmd->add_option("-o", report.out, "the report's folder")->type_name("REPORT_DIR")->required();
  report_cmd->add_option("--milestones", report.milestones, "a milestone table of these returns (default: none)")
      ->type_name("50,100,...")
      ->delimiter(',')
      ->allow_extra_args(false)
      ->check(number());
  report_cmd->add_option("--x", report.x, "the metrics.csv column along the figure's x")->capture_default_str();
  report_cmd->add_option("--smooth", report.smooth, "the figure's Gaussian sigma, in evaluation points")
      ->check(number(0, 1000))
      ->capture_default_str();

  RenderArgs render;
  RenderOptions& ro = render.options;
  std::string size;
  auto* render_cmd = app.add_subcommand(
      "render", "play a run's evaluation episodes (newest checkpoint of RUN_DIR, the same seeds as its evaluation) "
                "and draw them offscreen: an H.264 video (needs ffmpeg), a GIF, or a PNG strip");
  render_cmd->add_option("SOURCE", render.source, "a run folder, or a checkpoint in one")->type_name("RUN_DIR|CHECKPOINT")->required();
  render_cmd->add_option("-o", ro.output, "the file to draw the episodes into")->type_name("OUT.mp4|OUT.gif|OUT.png");
  render_cmd->add_option("--values", ro.values,
                         "also write, a row a step, the learner's Q of the action played, Q of its own greedy action "
                         "there and the discounted return that followed (with or without -o)")
      ->type_name("VALUES.csv");
  render_cmd->add_option("--policy", ro.policy, "learner, an explorer's policy (such as qx), or random")->capture_default_str();
  render_cmd->add_option("--episodes", ro.episodes, "episodes to play")->check(whole_number(1))->capture_default_str();
  render_cmd->add_option("--steps", ro.max_steps, "steps per episode (0: the env's episode length)")
      ->check(whole_number(0))
      ->capture_default_str();
  render_cmd->add_option("--size", size, "the frame's size, 16 to 4096 each way (default 480x360)")
      ->type_name("WIDTHxHEIGHT")
      ->check(CLI::Validator(
          [&ro](std::string& text) -> std::string {
            int w = 0, h = 0;
            char tail = 0;
            if (std::sscanf(text.c_str(), "%dx%d%c", &w, &h, &tail) != 2 || w < 16 || h < 16 || w > 4096 || h > 4096)
              return "expects WIDTHxHEIGHT between 16 and 4096, got '" + text + "'";
            ro.width = w;
            ro.height = h;
            return "";
          },
          "WxH"));
  render_cmd->add_option("--fps", ro.fps, "frames per second of a video or GIF")->check(whole_number(1, 240))->capture_default_str();
  render_cmd->add_option("--every", ro.every, "draw every n-th step")->check(whole_number(1))->capture_default_str();
  render_cmd->add_option("--frames", ro.strip_frames, "frames in a PNG strip")->check(whole_number(1, 256))->capture_default_str();
  add_overrides(*render_cmd, render.overrides, "a manifest setting, after the run's (repeatable)");
  add_plugin_options(*render_cmd, render.plugins);

  PluginOptions plugins;
  auto* plugins_cmd = app.add_subcommand("plugins", "list every plugin and component with its parameters");
  add_plugin_options(*plugins_cmd, plugins);

  CheckArgs check;
  auto* check_cmd = app.add_subcommand(
      "check", "run the conformance suites on one component or on every component of a plugin file, at its defaults "
               "or the --set values; GoogleTest's --gtest_* flags pass through");
  check_cmd->add_option("TARGET", check.target, "a component id or a plugin file")->type_name("ID|PLUGIN_FILE")->required();
  add_overrides(*check_cmd, check.overrides, "a parameter of the component (repeatable)", "KEY=VALUE");
  add_plugin_options(*check_cmd, check.plugins);
  check_cmd->allow_extras();  // the --gtest_* flags, checked below

  NewArgs made;
  auto* new_cmd = app.add_subcommand(
      "new", "write a complete out-of-tree plugin project (CMake, a source that passes xplore check as it is, a "
             "README, a manifest that runs it) to build against the installed SDK");
  new_cmd->add_option("KIND", made.kind, "what the plugin offers")->check(CLI::IsMember(plugin_kinds()))->required();
  new_cmd->add_option("NAME", made.name, "the plugin's name, a lower-case identifier (its .so: xplore_NAME.so)")->required();
  new_cmd->add_option("DIR", made.dir, "the project's folder, new or empty (default: ./NAME)");

  app.add_subcommand("version", "print the kernel and SDK versions, the build and the machine");

  try {
    auto args = joined_sbatch_values(argc, argv);
    app.parse(args);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) return app.exit(e);  // --help
    if (argc == 1) {  // bare `xplore`: the overview, as a usage error
      std::fputs(app.help().c_str(), stdout);
      return kExitUsage;
    }
    return usage_error(app, e.what());
  }
  for (const auto& extra : check_cmd->remaining()) {
    if (extra.rfind("--gtest_", 0) != 0) return unknown_argument(app, *check_cmd, extra);
    check.gtest_flags.push_back(extra);
  }
  // the kernels' instruction set, chosen once for the process: a bad XPLORE_ISA stops here,
  // before any run starts
  try {
    nn::active_isa();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "xplore: %s\n", e.what());
    return kExitUsage;
  }
  if (*run_cmd) return cmd_run(run);
  if (*resume_cmd) return cmd_resume(resume);
  if (*status_cmd) return cmd_sweep_status(sweep);
  if (*run_one_cmd) return cmd_sweep_run_one(sweep, run_index);
  if (*sweep_cmd) {
    if (sweep.file.empty()) return usage_error(app, "SWEEP is required");
    return cmd_sweep(sweep);
  }
  if (*plot_cmd) return cmd_plot(plot);
  if (*table_cmd) return cmd_table(table);
  if (*report_cmd) return cmd_report(report);
  if (*render_cmd) return cmd_render(render);
  if (*plugins_cmd) return cmd_plugins(plugins);
  if (*check_cmd) return cmd_check(check);
  if (*new_cmd) return cmd_new(made);
  return cmd_version();
}
