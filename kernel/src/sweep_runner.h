// SPDX-License-Identifier: MIT
// Carrying out a sweep: a pool of local processes, or one Slurm job array; and the
// table of where its runs stand and what they reached.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "sweep.h"

namespace xplore::kernel {

struct SweepOptions {
  int jobs = 1;                            // local: runs at once
  std::filesystem::path xplore;            // the program each run is (this one)
  std::vector<std::string> run_args;       // passed on to every run (--plugin-path, --set, --seeds)
  std::vector<std::string> sbatch_args;    // slurm: extra sbatch options (--partition=..)
};

// The runs a submission starts: all but the done and the still running ones (failed and
// interrupted runs go again; the run itself resumes from its checkpoint).
std::vector<const SweepRun*> runs_to_start(const Sweep& sweep);

// Runs every run to start in at most `jobs` processes at once, each `xplore sweep
// run-one`; prints a line as each starts and ends. Returns the number that failed.
int run_local(const Sweep& sweep, const SweepOptions& options);

// Writes <sweep>/slurm/array.sbatch (one array task per run to start, each `xplore sweep
// run-one FILE $SLURM_ARRAY_TASK_ID`) and submits it with sbatch. Returns sbatch's exit code.
int submit_slurm(const Sweep& sweep, const SweepOptions& options);

// Counts by state, then one line per variant: runs done, final evaluation return mean and
// std over seeds, and how many reached the goal (final eval_success >= 0.5) where the task
// reports success.
void print_sweep_table(const Sweep& sweep);

}  // namespace xplore::kernel
