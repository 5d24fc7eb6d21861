// SPDX-License-Identifier: MIT
// Reading finished runs back: which task and method a run folder holds, and its metrics.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace xplore::kernel {

struct RunRecord {
  std::filesystem::path dir;
  std::string task;    // the env id
  std::string method;  // the explorer id (label_variants adds the run name where needed)
  std::string name;    // run.name
  std::int64_t seed = 0;
  std::int64_t total_steps = 0;  // trainer.total_steps (0 where the manifest has none)
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;  // NaN where a cell is empty

  // Whether the run reached its budget: its last metrics row is at trainer.total_steps (a
  // run still going, or stopped and not resumed, has not).
  bool finished() const;
  // Whether metrics.csv has this column.
  bool has_column(const std::string& name) const;
  // The column's values, NaN where missing; throws naming the run when there is no such column.
  std::vector<double> column(const std::string& name) const;
};

// Reads manifest.resolved.toml and metrics.csv of a run folder; throws std::runtime_error
// naming the folder and what is missing.
RunRecord read_run(const std::filesystem::path& dir);

// Where runs of one task and explorer come from more than one run.name (variants of a
// sweep: an ablation, another R_Q), each one's method becomes "EXPLORER [RUN_NAME]", so
// they are curves and rows of their own, not seeds of one.
void label_variants(std::vector<RunRecord>& runs);

// Runs grouped by (task, method), each group sorted by seed: a curve, a table row.
using RunGroups = std::map<std::pair<std::string, std::string>, std::vector<const RunRecord*>>;
RunGroups group_by_task_and_method(const std::vector<RunRecord>& runs);

// Run folders given on the command line: each argument is a run folder, or a folder that
// holds run folders somewhere below it.
std::vector<std::filesystem::path> find_runs(const std::vector<std::string>& args);

}  // namespace xplore::kernel
