// SPDX-License-Identifier: MIT
// Run folders read back for plots and tables.
#include "run_reader.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include <toml++/toml.h>

namespace fs = std::filesystem;

namespace xplore::kernel {

bool RunRecord::has_column(const std::string& name) const {
  return std::find(columns.begin(), columns.end(), name) != columns.end();
}

std::vector<double> RunRecord::column(const std::string& name) const {
  const auto it = std::find(columns.begin(), columns.end(), name);
  if (it == columns.end()) throw std::runtime_error(dir.string() + "/metrics.csv has no column '" + name + "'");
  const auto i = static_cast<std::size_t>(it - columns.begin());
  std::vector<double> out;
  for (const auto& r : rows) out.push_back(i < r.size() ? r[i] : std::nan(""));
  return out;
}

bool RunRecord::finished() const {
  if (rows.empty() || !has_column("step")) return false;
  const double last = column("step").back();
  return total_steps > 0 && last >= static_cast<double>(total_steps);
}

RunRecord read_run(const fs::path& dir) {
  RunRecord r;
  r.dir = dir;
  const fs::path manifest = dir / "manifest.resolved.toml";
  if (!fs::exists(manifest)) throw std::runtime_error(dir.string() + " is not a run folder (no manifest.resolved.toml)");
  toml::table t;
  try {
    t = toml::parse_file(manifest.string());
  } catch (const toml::parse_error& e) {
    throw std::runtime_error(manifest.string() + ": " + std::string(e.description()));
  }
  r.task = t["env"]["id"].value_or(std::string("?"));
  r.method = t["explorer"]["id"].value_or(std::string("?"));
  r.name = t["run"]["name"].value_or(std::string("?"));
  r.seed = t["run"]["seed"].value_or(std::int64_t{0});
  r.total_steps = t["trainer"]["total_steps"].value_or(std::int64_t{0});

  std::ifstream csv(dir / "metrics.csv");
  if (!csv) throw std::runtime_error(dir.string() + " has no metrics.csv");
  std::string line;
  if (!std::getline(csv, line)) throw std::runtime_error(dir.string() + "/metrics.csv is empty");
  std::stringstream hs(line);
  for (std::string c; std::getline(hs, c, ',');) r.columns.push_back(c);
  while (std::getline(csv, line)) {
    std::vector<double> row;
    std::size_t start = 0;
    for (;;) {
      const auto comma = line.find(',', start);
      const std::string cell = line.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
      row.push_back(cell.empty() ? std::nan("") : std::strtod(cell.c_str(), nullptr));
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    r.rows.push_back(std::move(row));
  }
  return r;
}

std::vector<fs::path> find_runs(const std::vector<std::string>& args) {
  std::vector<fs::path> out;
  for (const auto& a : args) {
    const fs::path p = a;
    if (fs::exists(p / "metrics.csv")) {
      out.push_back(p);
      continue;
    }
    if (!fs::is_directory(p)) throw std::runtime_error(a + ": no such run folder");
    for (const auto& e : fs::recursive_directory_iterator(p))
      if (e.path().filename() == "metrics.csv") out.push_back(e.path().parent_path());
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  if (out.empty()) throw std::runtime_error("no run folders (with a metrics.csv) found");
  return out;
}

void label_variants(std::vector<RunRecord>& runs) {
  std::map<std::pair<std::string, std::string>, std::set<std::string>> names;
  for (const auto& r : runs) names[{r.task, r.method}].insert(r.name);
  for (auto& r : runs)
    if (names[{r.task, r.method}].size() > 1) r.method += " [" + r.name + "]";
}

RunGroups group_by_task_and_method(const std::vector<RunRecord>& runs) {
  RunGroups g;
  for (const auto& r : runs) g[{r.task, r.method}].push_back(&r);
  for (auto& [key, members] : g)
    std::sort(members.begin(), members.end(), [](auto* a, auto* b) { return a->seed < b->seed; });
  return g;
}

}  // namespace xplore::kernel
