// SPDX-License-Identifier: MIT
// The `xplore` commands, each taking what its command line gave (main.cc parses it with
// CLI11, checks every value's form and says so when one is wrong). Each returns the
// process's exit status: 0, kExitFailure when a run or a check failed, kExitUsage for a
// bad manifest or argument found only once the command looks at it.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "render.h"

namespace xplore::kernel {

constexpr int kExitFailure = 1;  // a run or a check failed
constexpr int kExitUsage = 2;    // bad command line or manifest

// Where plugins come from: these folders first, then XPLORE_PLUGIN_PATH and the install folder.
struct PluginOptions {
  std::vector<std::string> paths;
  bool allow_writable = false;
};

struct RunArgs {
  std::string manifest;
  std::vector<std::string> overrides;  // --set SECTION.KEY=VALUE
  PluginOptions plugins;
  bool force = false;
};
int cmd_run(const RunArgs& a);

struct ResumeArgs {
  std::string run_dir;
  std::vector<std::string> overrides;
  PluginOptions plugins;
};
int cmd_resume(const ResumeArgs& a);

struct SweepArgs {
  std::string file;  // a sweep file, or (status) a sweep folder
  int jobs = 0;      // 0: one per core
  std::string backend = "local";
  std::vector<std::string> sbatch;
  std::string output;  // in place of the file's sweep.output; relative to the working folder
  std::vector<std::int64_t> seeds;
  std::vector<std::string> variants;  // only these of the file's variants
  std::vector<std::string> overrides;
  PluginOptions plugins;
};
int cmd_sweep(const SweepArgs& a);
int cmd_sweep_status(const SweepArgs& a);
// one run of a sweep (what a sweep's processes and Slurm tasks run)
int cmd_sweep_run_one(const SweepArgs& a, std::size_t index);

struct RenderArgs {
  std::string source;  // a run folder or a checkpoint in one
  RenderOptions options;
  std::vector<std::string> overrides;
  PluginOptions plugins;
};
int cmd_render(const RenderArgs& a);

struct ResultArgs {  // plot, table and report
  std::vector<std::string> runs;
  std::string out;
  std::string x = "step", y = "eval_return";
  double smooth = 1.0;
  std::vector<double> milestones;  // empty: table's 50,100,200,300; report's none (no table)
};
int cmd_plot(const ResultArgs& a);
int cmd_table(const ResultArgs& a);
int cmd_report(const ResultArgs& a);

int cmd_plugins(const PluginOptions& plugins);

struct CheckArgs {
  std::string target;  // a component id or a plugin file
  std::vector<std::string> overrides;
  std::vector<std::string> gtest_flags;
  PluginOptions plugins;
};
int cmd_check(const CheckArgs& a);

int cmd_version();

struct NewArgs {
  std::string kind;  // env, explorer or learner
  std::string name;
  std::string dir;   // default: ./NAME
};
int cmd_new(const NewArgs& a);

}  // namespace xplore::kernel
