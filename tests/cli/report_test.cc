// SPDX-License-Identifier: MIT
// `xplore report` end to end: real runs of two methods (one with a second policy) over
// two seeds, reported; the numbers in REPORT.md are checked against the runs' own
// metrics.csv, a run stopped part-way is left out and named, and the hand-written
// notes.md is carried into it.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "cli_helpers.h"

namespace {

using namespace xplore_cli_test;

// The values of one column of a metrics.csv, found by name.
std::vector<double> column(const fs::path& csv, const std::string& name) {
  std::istringstream in(read(csv));
  std::string line, cell;
  std::getline(in, line);
  int index = 0;
  bool found = false;
  for (std::istringstream header(line); std::getline(header, cell, ',');) {
    if (cell == name) {
      found = true;
      break;
    }
    ++index;
  }
  EXPECT_TRUE(found) << csv << " has no column " << name;
  std::vector<double> out;
  while (std::getline(in, line)) {
    std::istringstream cells(line);
    for (int i = 0; i <= index; ++i) std::getline(cells, cell, ',');
    out.push_back(cell.empty() ? std::nan("") : std::stod(cell));
  }
  return out;
}

std::string one_decimal(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

TEST_F(CliRun, report_gives_the_runs_numbers_settings_provenance_and_notes) {
  const fs::path runs = out / "runs";
  const std::string common = " --set run.output=" + runs.string() + " --set trainer.total_steps=600 --set trainer.eval_every=200";
  for (int seed : {1, 2}) {
    ASSERT_EQ(run("run " + data("tiny.toml") + common + " --set run.name=eps --set run.seed=" + std::to_string(seed)).exit_code, 0);
    ASSERT_EQ(run("run " + data("tiny.toml") + common + " --set run.name=qx --set 'explorer={ id = \"qxplore-v1\" }'" +
                  " --set trainer.total_steps=300 --set trainer.eval_every=100 --set run.seed=" + std::to_string(seed))
                  .exit_code,
              0);
  }
  // a third seed stopped part-way: its metrics.csv ends after the first row, as a killed
  // run's does (rows are appended as they come)
  ASSERT_EQ(run("run " + data("tiny.toml") + common + " --set run.name=eps --set run.seed=3").exit_code, 0);
  const fs::path cut = runs / "eps" / "seed3" / "metrics.csv";
  std::string first_rows;
  {
    std::istringstream in(read(cut));
    std::string header, row;
    std::getline(in, header);
    std::getline(in, row);
    first_rows = header + "\n" + row + "\n";
    ASSERT_NE(row.substr(0, row.find(',')), "600") << "the first row is not the last";
  }
  { std::ofstream(cut) << first_rows; }
  const std::string cut_step = first_rows.substr(first_rows.find('\n') + 1, first_rows.find(',', first_rows.find('\n')) - first_rows.find('\n') - 1);

  const fs::path report_dir = out / "study";
  fs::create_directories(report_dir);
  { std::ofstream(report_dir / "notes.md") << "## Against the paper\n\nhand-written reading of the numbers\n"; }

  const auto r = run("report " + runs.string() + " -o " + report_dir.string() + " --milestones -1e9,1e9");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("4 runs -> "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("(1 not at their trainer.total_steps yet, left out)"), std::string::npos) << r.output;
  const std::string md = read(report_dir / "REPORT.md");
  // the stopped run is named and left out of every number: the rows below count 2 seeds
  EXPECT_NE(md.find("Left out, not at their `trainer.total_steps` yet: ../runs/eps/seed3 (step " + cut_step + " of 600)."),
            std::string::npos)
      << md.substr(0, 600);
  EXPECT_EQ(md.rfind("# study: results\n", 0), 0u) << md.substr(0, 80);
  EXPECT_EQ(read(report_dir / "figure.png").substr(1, 3), "PNG");
  EXPECT_NE(read(report_dir / "figure.csv").find("qxplore-v1 (qx)"), std::string::npos);

  // final and best returns: the mean over seeds of each seed's last and largest evaluation
  for (const auto& [name, method, col] : {std::tuple{"eps", "epsilon_greedy-v1", "eval_return"},
                                          std::tuple{"qx", "qxplore-v1", "eval_return"},
                                          std::tuple{"qx", "qxplore-v1 (qx)", "qx/eval_return"}}) {
    double final_sum = 0, best_sum = 0;
    std::string per_seed;
    for (int seed : {1, 2}) {
      const auto v = column(runs / name / ("seed" + std::to_string(seed)) / "metrics.csv", col);
      ASSERT_FALSE(v.empty());
      final_sum += v.back();
      double best = v.front();
      for (double x : v) best = std::max(best, x);
      best_sum += best;
      per_seed += (seed == 1 ? "" : ", ") + std::to_string(seed) + ": " + one_decimal(v.back());
    }
    const std::string row = std::string("| classic/Pendulum-v1 | ") + method + " | 2 | ";
    const auto at = md.find(row);
    ASSERT_NE(at, std::string::npos) << "no row for " << method << " in\n" << md;
    const std::string line = md.substr(at, md.find('\n', at) - at);
    EXPECT_NE(line.find("| " + one_decimal(final_sum / 2) + " +/- "), std::string::npos) << line;
    EXPECT_NE(line.find("| " + one_decimal(best_sum / 2) + " +/- "), std::string::npos) << line;
    EXPECT_NE(line.find(per_seed + " |"), std::string::npos) << line;
  }
  // QXplore's env steps are twice its iterations: both methods' rows say 600
  EXPECT_NE(md.find("| classic/Pendulum-v1 | qxplore-v1 | 2 | 600 |"), std::string::npos) << md;

  // milestones: -1e9 is reached at the first evaluation, 1e9 never
  EXPECT_NE(md.find("## Milestones"), std::string::npos);
  EXPECT_NE(md.find("| never |"), std::string::npos) << md;
  // settings: common ones once, the explorer's under each method
  EXPECT_NE(md.find("| `env.id` | `'classic/Pendulum-v1'` |"), std::string::npos) << md;
  EXPECT_NE(md.find("| `explorer.id` | `'epsilon_greedy-v1'` | `'qxplore-v1'` |"), std::string::npos) << md;
  EXPECT_NE(md.find("| `explorer.ratio_q` | - | `0.75` |"), std::string::npos) << md;
  // provenance: the commit line of the runs' logs, plugin hashes, four runs
  EXPECT_NE(md.find("- commit: "), std::string::npos);
  EXPECT_EQ(md.find("- commit: unknown"), std::string::npos) << md;
  EXPECT_NE(md.find("| td3_cem 1.0.0 | `"), std::string::npos) << md;
  EXPECT_NE(md.find("- runs: 4,"), std::string::npos) << md;
  // the notes come last, verbatim
  EXPECT_NE(md.find("hand-written reading of the numbers"), std::string::npos);

  // the folder given as "." (a study's own folder, from inside it) keeps the study's name
  const auto dot = run("report " + runs.string() + " -o " + (report_dir / ".").string() + " --milestones -1e9,1e9");
  ASSERT_EQ(dot.exit_code, 0) << dot.output;
  EXPECT_EQ(read(report_dir / "REPORT.md"), md);

  // bad input: no runs, or a bad milestone, is an error naming what was wrong
  const auto none = run("report " + report_dir.string() + " -o " + (out / "x").string());
  EXPECT_EQ(none.exit_code, 1);
  EXPECT_NE(none.output.find("no run folders"), std::string::npos) << none.output;
  const auto unfinished = run("report " + (runs / "eps" / "seed3").string() + " -o " + (out / "x").string());
  EXPECT_EQ(unfinished.exit_code, 1);
  EXPECT_NE(unfinished.output.find("none of the 1 run folders has reached its trainer.total_steps yet"), std::string::npos)
      << unfinished.output;
  const auto bad = run("report " + runs.string() + " -o " + (out / "x").string() + " --milestones 50,abc");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("xplore report: --milestones: expects a finite number, got 'abc'"), std::string::npos) << bad.output;

  // two variants of one explorer (run names of their own, as a sweep's variants have) are
  // two methods, not seeds of one; an explorer with one run name keeps its plain id
  ASSERT_EQ(run("run " + data("tiny.toml") + common + " --set run.name=qx_half --set 'explorer={ id = \"qxplore-v1\", ratio_q = 0.5 }'" +
                " --set trainer.total_steps=300 --set trainer.eval_every=100 --set run.seed=1")
                .exit_code,
            0);
  const auto variants = run("report " + runs.string() + " -o " + (out / "variants").string());
  ASSERT_EQ(variants.exit_code, 0) << variants.output;
  const std::string vmd = read(out / "variants" / "REPORT.md");
  EXPECT_NE(vmd.find("| classic/Pendulum-v1 | qxplore-v1 [qx] | 2 | 600 |"), std::string::npos) << vmd;
  EXPECT_NE(vmd.find("| classic/Pendulum-v1 | qxplore-v1 [qx_half] | 1 | 600 |"), std::string::npos) << vmd;
  EXPECT_NE(vmd.find("| classic/Pendulum-v1 | qxplore-v1 [qx_half] (qx) | 1 |"), std::string::npos) << vmd;
  EXPECT_NE(vmd.find("| classic/Pendulum-v1 | epsilon_greedy-v1 | 2 |"), std::string::npos) << vmd;
}

// The env's episode measures get a table of their own: per method and column, the mean
// over seeds of each seed's mean over its rows, and of its last row; Pendulum, which
// measures nothing, has no such section
TEST_F(CliRun, report_tables_the_episode_measures_of_each_actor_and_evaluation) {
  const fs::path runs = out / "runs";
  const std::string car = " --set run.output=" + runs.string() +
                          " --set env.id=classic/MountainCarContinuous-v0 --set env.max_episode_steps=50";
  for (int seed : {1, 2})
    ASSERT_EQ(run("run " + data("tiny.toml") + car + " --set run.name=qx --set 'explorer={ id = \"qxplore-v1\" }'" +
                  " --set run.seed=" + std::to_string(seed))
                  .exit_code,
              0);
  const auto r = run("report " + runs.string() + " -o " + (out / "study").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string md = read(out / "study" / "REPORT.md");
  ASSERT_NE(md.find("## Episode measures"), std::string::npos) << md;
  auto three = [](double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3f", v);
    return std::string(buf);
  };
  for (const char* col : {"env/q_actor/x_max", "env/qx_actor/x_max", "eval_x_max", "qx/eval_x_max"}) {
    double mean_sum = 0, final_sum = 0;
    for (int seed : {1, 2}) {
      const auto v = column(runs / "qx" / ("seed" + std::to_string(seed)) / "metrics.csv", col);
      ASSERT_FALSE(v.empty());
      double sum = 0;
      for (double x : v) sum += x;
      mean_sum += sum / static_cast<double>(v.size());
      final_sum += v.back();
    }
    const std::string row = std::string("| classic/MountainCarContinuous-v0 | qxplore-v1 | `") + col + "` | 2 | ";
    const auto at = md.find(row);
    ASSERT_NE(at, std::string::npos) << "no row for " << col << " in\n" << md;
    const std::string line = md.substr(at, md.find('\n', at) - at);
    EXPECT_NE(line.find("| " + three(mean_sum / 2) + " +/- "), std::string::npos) << line;
    EXPECT_NE(line.find("| " + three(final_sum / 2) + " +/- "), std::string::npos) << line;
  }
  ASSERT_EQ(run("run " + data("tiny.toml") + " --set run.output=" + (out / "pendulum").string()).exit_code, 0);
  ASSERT_EQ(run("report " + (out / "pendulum").string() + " -o " + (out / "pendulum_study").string()).exit_code, 0);
  EXPECT_EQ(read(out / "pendulum_study" / "REPORT.md").find("## Episode measures"), std::string::npos);
}

}  // namespace
