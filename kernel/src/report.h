// SPDX-License-Identifier: MIT
// `xplore report`: a study's REPORT.md made from its run folders alone - the figure and
// its CSV, per-method final and best results with their spread over seeds, the
// milestone table, the settings, and the provenance (commit, plugin hashes, machine,
// wall time) - so anyone can regenerate a committed report from the runs beside it.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "run_reader.h"

namespace xplore::kernel {

struct ReportOptions {
  std::filesystem::path out;       // the report folder: REPORT.md, figure.png, figure.csv, ...
  std::vector<double> milestones;  // the milestone table's columns; empty: no table
  std::string x_column = "env_steps";
  double smooth = 1.0;  // Gaussian sigma in evaluation points, as xplore plot
};

// Writes the report of `runs` into options.out. A file `notes.md` already in that folder
// (the study's reading of its numbers against the paper, written by hand) is copied into
// REPORT.md under its own heading, so the whole report is regenerated in one command.
// Returns the path of REPORT.md; throws std::runtime_error naming what is missing.
std::filesystem::path write_report(const std::vector<RunRecord>& runs, const ReportOptions& options);

}  // namespace xplore::kernel
