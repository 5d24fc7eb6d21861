// SPDX-License-Identifier: MIT
// Sweeps: one TOML file names a base manifest, named variants, a grid over manifest keys
// and seeds; every combination is one run with its own folder, log and status.
//
//   [sweep]
//   name = "quickstart"              # the sweep folder is <output>/<name>
//   base = "base.toml"               # optional: else this file's own [run] ... [explorer]
//   output = "runs"                  # relative to this file
//   seeds = [1, 2, 3]
//   [sweep.variants.qxplore]         # optional: named sets of overrides, --set style
//   explorer = { id = "qxplore-v1", ratio_q = 0.75 }   # a whole section, or
//   "trainer.total_steps" = 30000                         # one key
//   [sweep.axes.task.cheetah]        # optional: more named axes, crossed with the variants
//   "env.id" = "mujoco/SparseHalfCheetah-v1"            # (labels join: variant_axis..._grid)
//   [sweep.grid]                     # optional: every combination of these values
//   "learner.lr" = [1e-3, 3e-4]
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace xplore::kernel {

struct SweepRun {
  std::size_t index = 0;
  std::string label;  // the variant and grid values, e.g. "qxplore" or "qxplore_lr-0.001"; the run name
  std::int64_t seed = 0;
  std::vector<std::string> overrides;  // "section.key=value", as --set takes them
  std::filesystem::path dir;           // the run folder
  std::filesystem::path log;           // every attempt's output, appended
  std::filesystem::path status;        // running / done / failed
};

struct Sweep {
  std::filesystem::path file;  // the sweep file
  std::filesystem::path base;  // the manifest runs start from
  std::string name;
  std::filesystem::path dir;   // <output>/<name>
  std::vector<SweepRun> runs;  // variants x axes x grid x seeds, in that order, each as the file lists it
};

// What the command line changes in a sweep: all optional.
struct SweepOverrides {
  std::filesystem::path output;         // in place of sweep.output (the sweep folder's parent)
  std::vector<std::int64_t> seeds;      // in place of sweep.seeds
  std::vector<std::string> variants;    // only these of sweep.variants (each must be one)
  std::vector<std::string> settings;    // --set overrides for every run, after the variants'
};

// Reads a sweep file; errors (ManifestError) name file:line:column and what was expected.
Sweep load_sweep(const std::filesystem::path& file, const SweepOverrides& overrides = {});

enum class RunState { pending, running, interrupted, failed, done };
const char* to_string(RunState s);

// A run's state from its status file: running while its process (on this host) lives,
// interrupted when that process is gone without a word.
RunState run_state(const SweepRun& run);

// Writes a run's status file ("running PID HOST TIME", "done TIME", "failed CODE TIME").
void write_status(const SweepRun& run, RunState state, int exit_code = 0);

}  // namespace xplore::kernel
