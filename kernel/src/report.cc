// SPDX-License-Identifier: MIT
// The study report: curves and numbers from plot.h, settings from the resolved
// manifests, provenance from each run's log.txt and plugins.txt.
#include "report.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include <toml++/toml.h>

#include "plot.h"

namespace fs = std::filesystem;

namespace xplore::kernel {
namespace {

constexpr const char* kReturn = "eval_return";
constexpr const char* kSuccess = "eval_success";

// The explorer's own policies a run evaluates (columns "POLICY/eval_return").
std::vector<std::string> policies_of(const RunRecord& r) {
  std::vector<std::string> out;
  const std::string suffix = std::string("/") + kReturn;
  for (const auto& c : r.columns)
    if (c.size() > suffix.size() && c.compare(c.size() - suffix.size(), suffix.size(), suffix) == 0)
      out.push_back(c.substr(0, c.size() - suffix.size()));
  return out;
}

// The run as seen through one of its explorer's policies: that policy's columns under the
// learner's names, and the method labelled "method (policy)".
RunRecord as_policy(const RunRecord& r, const std::string& policy) {
  RunRecord p = r;
  p.method = r.method + " (" + policy + ")";
  for (auto& c : p.columns) {
    if (c == kReturn || c == kSuccess) c = "learner's " + c;
    else if (c == policy + "/" + kReturn) c = kReturn;
    else if (c == policy + "/" + kSuccess) c = kSuccess;
  }
  return p;
}

// Every run, and every run again per policy of its explorer.
std::vector<RunRecord> with_policies(const std::vector<RunRecord>& runs) {
  std::vector<RunRecord> out = runs;
  for (const auto& r : runs)
    for (const auto& p : policies_of(r)) out.push_back(as_policy(r, p));
  return out;
}

// The finite values of a column.
std::vector<double> finite(const RunRecord& r, const std::string& c) {
  std::vector<double> out;
  if (!r.has_column(c)) return out;
  for (double v : r.column(c))
    if (std::isfinite(v)) out.push_back(v);
  return out;
}

struct Spread {
  double mean = std::nan(""), std = std::nan("");
  int n = 0;
};

// Mean and population std (as the figures' bands).
Spread spread(const std::vector<double>& v) {
  Spread s;
  s.n = static_cast<int>(v.size());
  if (v.empty()) return s;
  double sum = 0, sum_sq = 0;
  for (double x : v) sum += x;
  s.mean = sum / s.n;
  for (double x : v) sum_sq += (x - s.mean) * (x - s.mean);
  s.std = std::sqrt(sum_sq / s.n);
  return s;
}

std::string fixed(double v, int digits = 1) {
  if (!std::isfinite(v)) return "-";
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(digits);
  o << v;
  return o.str();
}

std::string mean_std(const Spread& s, int digits = 1) {
  if (s.n == 0) return "-";
  return fixed(s.mean, digits) + " +/- " + fixed(s.std, digits);
}

using Group = std::vector<const RunRecord*>;
using Groups = RunGroups;

// Final (last row) and best (largest row) of a column, per run of a group.
void results_table(std::ostream& md, const Groups& groups, const std::string& column, const std::string& what,
                   int digits) {
  md << "| task | method | seeds | env steps | final " << what << " | best " << what << " | final, per seed |\n";
  md << "|---|---|---|---|---|---|---|\n";
  for (const auto& [key, members] : groups) {
    std::vector<double> finals, bests;
    std::string per_seed;
    double env_steps = std::numeric_limits<double>::infinity();
    for (const auto* r : members) {
      const auto v = finite(*r, column);
      if (v.empty()) continue;
      finals.push_back(v.back());
      bests.push_back(*std::max_element(v.begin(), v.end()));
      const auto steps = finite(*r, "env_steps");
      if (!steps.empty()) env_steps = std::min(env_steps, steps.back());
      per_seed += (per_seed.empty() ? "" : ", ") + std::to_string(r->seed) + ": " + fixed(v.back(), digits);
    }
    if (finals.empty()) continue;
    md << "| " << key.first << " | " << key.second << " | " << finals.size() << " | "
       << (std::isfinite(env_steps) ? fixed(env_steps, 0) : "-") << " | " << mean_std(spread(finals), digits) << " | "
       << mean_std(spread(bests), digits) << " | " << per_seed << " |\n";
  }
}

// The columns of the env's episode measures a run has, in its order: each actor's training
// episodes' (env/NAME, env/ACTOR/NAME), then the evaluations' (eval_NAME, POLICY/eval_NAME).
std::vector<std::string> measure_columns(const RunRecord& r) {
  std::set<std::string> names;
  for (const auto& c : r.columns)
    if (c.rfind("env/", 0) == 0) names.insert(c.substr(c.rfind('/') + 1));
  std::vector<std::string> training, evaluation;
  for (const auto& c : r.columns) {
    const std::string last = c.substr(c.rfind('/') + 1);
    if (c.rfind("env/", 0) == 0) training.push_back(c);
    else if (last.rfind("eval_", 0) == 0 && names.count(last.substr(5))) evaluation.push_back(c);
  }
  training.insert(training.end(), evaluation.begin(), evaluation.end());
  return training;
}

// Each measure column of each group: its mean over the run and its last row, each mean +/-
// std over seeds; nothing where no run has a measure.
void measures_section(std::ostream& md, const Groups& groups) {
  std::ostringstream rows;
  for (const auto& [key, members] : groups) {
    if (members.empty()) continue;
    for (const auto& column : measure_columns(*members.front())) {
      std::vector<double> means, finals;
      for (const auto* r : members) {
        const auto v = finite(*r, column);
        if (v.empty()) continue;
        means.push_back(spread(v).mean);
        finals.push_back(v.back());
      }
      if (means.empty()) continue;
      rows << "| " << key.first << " | " << key.second << " | `" << column << "` | " << means.size() << " | "
           << mean_std(spread(means), 3) << " | " << mean_std(spread(finals), 3) << " |\n";
    }
  }
  if (rows.str().empty()) return;
  md << "\n## Episode measures\n\nWhat the env measured over the episodes beside their return (its README says "
        "what each measure is): `env/...` over each actor's training episodes, `eval_...` over the greedy "
        "evaluations. Per seed the mean of the column's rows over the run and its last row, then mean +/- "
        "population std over seeds.\n\n| task | method | column | seeds | mean over the run | final |\n"
        "|---|---|---|---|---|---|\n"
     << rows.str();
}

// "section.key" -> value for every leaf of a resolved manifest.
void flatten(const toml::table& t, const std::string& prefix, std::map<std::string, std::string>& out) {
  for (const auto& [k, node] : t) {
    const std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (const auto* sub = node.as_table()) {
      flatten(*sub, key, out);
    } else {
      std::ostringstream v;
      // doubles with the digits that matter (toml++ prints 0.1 as 0.10000000000000001)
      if (const auto* d = node.as_floating_point()) v << std::setprecision(10) << d->get();
      else node.visit([&v](const auto& value) { v << value; });
      out[key] = v.str();
    }
  }
}

std::map<std::string, std::string> settings_of(const RunRecord& r) {
  std::map<std::string, std::string> s;
  flatten(toml::parse_file((r.dir / "manifest.resolved.toml").string()), "", s);
  // what differs between seeds and machines, not between settings
  for (const char* k : {"run.seed", "run.name", "run.output", "run.plugin_paths"}) s.erase(k);
  return s;
}

void settings_section(std::ostream& md, const Groups& groups) {
  std::vector<std::string> labels;
  std::vector<std::map<std::string, std::string>> settings;
  for (const auto& [key, members] : groups) {
    labels.push_back(key.second + (groups.size() > 1 ? " on " + key.first : ""));
    settings.push_back(settings_of(*members.front()));
  }
  std::set<std::string> keys;
  for (const auto& s : settings)
    for (const auto& [k, v] : s) keys.insert(k);
  std::vector<std::string> common, differing;
  for (const auto& k : keys) {
    bool same = true;
    for (const auto& s : settings) same = same && s.count(k) && s.at(k) == settings.front().at(k);
    (same ? common : differing).push_back(k);
  }
  md << "Every parameter of the resolved manifests (defaults included). The same for every method:\n\n";
  md << "| key | value |\n|---|---|\n";
  for (const auto& k : common) md << "| `" << k << "` | `" << settings.front().at(k) << "` |\n";
  if (differing.empty()) return;
  md << "\nDifferent between methods:\n\n| key |";
  for (const auto& l : labels) md << " " << l << " |";
  md << "\n|---|";
  for (std::size_t i = 0; i < labels.size(); ++i) md << "---|";
  md << "\n";
  for (const auto& k : differing) {
    md << "| `" << k << "` |";
    for (const auto& s : settings) md << " " << (s.count(k) ? "`" + s.at(k) + "`" : "-") << " |";
    md << "\n";
  }
}

// What a run's log.txt says of its sessions: how many, and the values of each key the
// session headers give (commit, cpu, host, ...).
struct LogFacts {
  int sessions = 0;
  std::map<std::string, std::set<std::string>> values;
};

LogFacts read_log(const fs::path& dir) {
  LogFacts f;
  std::ifstream in(dir / "log.txt");
  bool in_header = false;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("session: ", 0) == 0) {
      ++f.sessions;
      in_header = true;
      continue;
    }
    if (in_header && line.rfind("  ", 0) == 0) {
      const auto colon = line.find(": ");
      if (colon != std::string::npos) f.values[line.substr(2, colon - 2)].insert(line.substr(colon + 2));
      continue;
    }
    in_header = false;
  }
  return f;
}

std::string joined(const std::set<std::string>& s) {
  std::string out;
  for (const auto& v : s) out += (out.empty() ? "" : "; ") + v;
  return out.empty() ? "unknown" : out;
}

void provenance_section(std::ostream& md, const std::vector<RunRecord>& runs, const fs::path& out) {
  std::map<std::string, std::set<std::string>> everything;  // key -> values over every session
  std::map<std::string, std::map<std::string, int>> plugin_hashes;  // "name version" -> sha -> runs
  double total_wall = 0;
  std::ostringstream per_run;
  per_run << "| run | seed | sessions | wall time (s) | iterations/s | commit |\n|---|---|---|---|---|---|\n";
  for (const auto& r : runs) {
    const LogFacts f = read_log(r.dir);
    for (const auto& [k, v] : f.values) everything[k].insert(v.begin(), v.end());
    const auto wall = finite(r, "wall_time_s"), rate = finite(r, "steps_per_s");
    if (!wall.empty()) total_wall += wall.back();
    std::set<std::string> commits;
    if (f.values.count("commit"))
      for (const auto& c : f.values.at("commit")) commits.insert(c.substr(0, 12) + (c.size() > 40 ? c.substr(40) : ""));
    per_run << "| " << fs::relative(fs::absolute(r.dir), out).string() << " | " << r.seed << " | " << f.sessions << " | "
            << fixed(wall.empty() ? std::nan("") : wall.back(), 0) << " | "
            << fixed(rate.empty() ? std::nan("") : rate.back(), 1) << " | " << joined(commits) << " |\n";
    std::ifstream p(r.dir / "plugins.txt");
    std::set<std::string> seen;  // a plugin counts once per run, whatever its sessions
    for (std::string line; std::getline(p, line);) {
      if (line.empty() || line[0] == '#') continue;
      std::istringstream cells(line);
      std::string sha, path, name, version;
      cells >> sha >> path >> name >> version;
      if (seen.insert(name + sha).second) ++plugin_hashes[name + " " + version][sha];
    }
  }
  md << "- runs: " << runs.size() << ", wall time " << fixed(total_wall, 0) << " s in all ("
     << fixed(total_wall / 3600.0, 2) << " hours, summed over runs; each run's `run.threads` is in the settings)\n";
  // "isa" since the kernels are chosen at run time; "gemm" in the logs of earlier builds
  for (const char* k : {"commit", "version", "build", "isa", "gemm", "cpu", "cores", "host"}) {
    const bool optional = std::string_view(k) == "isa" || std::string_view(k) == "gemm";
    if (optional && !everything.count(k)) continue;
    md << "- " << k << ": " << (everything.count(k) ? joined(everything.at(k)) : "unknown (runs older than the log's session headers)")
       << "\n";
  }
  md << "\nPlugins (SHA-256 from each run's `plugins.txt`; more than one hash for a plugin means its runs used "
        "different builds):\n\n| plugin | SHA-256 | runs |\n|---|---|---|\n";
  for (const auto& [plugin, hashes] : plugin_hashes)
    for (const auto& [sha, n] : hashes) md << "| " << plugin << " | `" << sha << "` | " << n << " |\n";
  md << "\n" << per_run.str();
}

// Draws `column` against x for every group that has it; false when none does.
bool figure(const std::vector<RunRecord>& runs, const ReportOptions& o, const std::string& column,
            const std::string& stem) {
  const auto curves = aggregate(runs, o.x_column, column, o.smooth);
  if (curves.empty()) return false;
  write_curves_csv(curves, o.out / (stem + ".csv"));
  draw_with_gnuplot(curves, fs::absolute(o.out / (stem + ".png")), o.x_column, column);
  return true;
}

}  // namespace

fs::path write_report(const std::vector<RunRecord>& given, const ReportOptions& o) {
  if (given.empty()) throw std::runtime_error("no runs to report");
  // only runs that reached their budget: a run still going (or stopped) would pull its
  // method's final return and spread towards an earlier point of training
  std::vector<RunRecord> runs;
  std::vector<const RunRecord*> unfinished;
  for (const RunRecord& r : given)
    if (r.finished()) runs.push_back(r);
    else unfinished.push_back(&r);
  if (runs.empty())
    throw std::runtime_error("none of the " + std::to_string(given.size()) +
                             " run folders has reached its trainer.total_steps yet (" + given.front().dir.string() +
                             ", ...): nothing to report");
  fs::create_directories(o.out);
  const auto all = with_policies(runs);
  const Groups groups = group_by_task_and_method(all);

  std::ostringstream md;
  // the study's name: its folder's, also when the folder is given as "." or with a slash
  fs::path folder = fs::absolute(o.out).lexically_normal();
  if (folder.filename().empty()) folder = folder.parent_path();
  md << "# " << folder.filename().string() << ": results\n\n";
  md << "Made by `xplore report` from " << runs.size() << (runs.size() == 1 ? " run folder" : " run folders")
     << "; run it again on the same folders to make this page again. ";
  if (!unfinished.empty()) {
    md << "Left out, not at their `trainer.total_steps` yet:";
    for (const RunRecord* r : unfinished) {
      const std::vector<double> steps = r->has_column("step") ? r->column("step") : std::vector<double>{};
      md << " " << fs::absolute(r->dir).lexically_normal().lexically_relative(fs::absolute(o.out).lexically_normal()).string() << " (step "
         << (steps.empty() ? std::string("none") : fixed(steps.back(), 0)) << " of " << r->total_steps << ")"
         << (r == unfinished.back() ? "." : ",");
    }
    md << " ";
  }
  md << "Policies an explorer evaluates besides the learner's are their own rows, as `method (policy)` "
        "(QXplore's `qx`: Qx's greedy policy).\n\n";

  md << "## Curves\n\n";
  const std::string smooth = "mean +/- 1 std over seeds, each seed Gaussian-smoothed (sigma " + fixed(o.smooth, 1) +
                             " evaluations)";
  if (figure(all, o, kReturn, "figure"))
    md << "![evaluation return](figure.png)\n\nEvaluation return against " << o.x_column << ", " << smooth
       << "; the data is `figure.csv`.\n\n";
  if (figure(all, o, kSuccess, "figure_success"))
    md << "![evaluation success](figure_success.png)\n\nEvaluation success rate against " << o.x_column << ", "
       << smooth << "; the data is `figure_success.csv`.\n\n";

  md << "## Results\n\nFinal: the last evaluation of each seed; best: each seed's highest evaluation; "
        "mean +/- population std over seeds. Evaluations are greedy, on fixed seeds.\n\n";
  results_table(md, groups, kReturn, "return", 1);
  bool any_success = false;
  for (const auto& r : all) any_success = any_success || !finite(r, kSuccess).empty();
  if (any_success) {
    md << "\n";
    results_table(md, groups, kSuccess, "success", 2);
  }

  if (!o.milestones.empty()) {
    md << "\n## Milestones\n\nTraining episodes over every actor (`env_episodes`) until the mean evaluation "
          "return over seeds first reaches each milestone (the paper's Table 1 form; `never`: not within the "
          "budget).\n\n| task | method | seeds |";
    for (double m : o.milestones) md << " " << fixed(m, 0) << " |";
    md << "\n|---|---|---|";
    for (std::size_t i = 0; i < o.milestones.size(); ++i) md << "---|";
    md << "\n";
    for (const auto& row : milestone_table(all, kReturn, o.milestones)) {
      md << "| " << row.task << " | " << row.method << " | " << row.seeds << " |";
      for (double e : row.episodes) md << " " << (e < 0 ? std::string("never") : fixed(e, 0)) << " |";
      md << "\n";
    }
  }

  measures_section(md, group_by_task_and_method(runs));

  md << "\n## Settings\n\n";
  settings_section(md, group_by_task_and_method(runs));
  md << "\n## Provenance\n\n";
  provenance_section(md, runs, fs::absolute(o.out));

  const fs::path notes = o.out / "notes.md";
  if (fs::exists(notes)) {
    std::ifstream in(notes);
    md << "\n---\n\n" << in.rdbuf();
  }
  const fs::path report = o.out / "REPORT.md";
  std::ofstream file(report);
  if (!(file << md.str())) throw std::runtime_error("cannot write " + report.string());
  return report;
}

}  // namespace xplore::kernel
