// SPDX-License-Identifier: MIT
// `xplore plot` and `xplore table`: curves over seeds (mean and +/- 1 std, Gaussian
// smoothed), drawn by gnuplot, and the paper's milestone table.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "run_reader.h"

namespace xplore::kernel {

// One method on one task, aggregated over its seeds.
struct Curve {
  std::string task, method;
  std::vector<double> x, mean, std;
  std::vector<int> seeds;  // how many runs cover each point
};

// Gaussian smoothing over neighbouring points (sigma in points; 0 leaves y as it is).
std::vector<double> gaussian_smooth(const std::vector<double>& y, double sigma);

// Groups runs by (task, method), smooths each run's y, puts every run on the x grid of
// the longest one (linear interpolation inside each run's range) and takes the mean and
// population std across the runs at each point.
std::vector<Curve> aggregate(const std::vector<RunRecord>& runs, const std::string& x_column,
                             const std::string& y_column, double sigma);

// Writes the aggregated CSV (task,method,x,mean,std,seeds).
void write_curves_csv(const std::vector<Curve>& curves, const std::filesystem::path& file);

// `s` as a gnuplot single-quoted string (quotes doubled, control characters as spaces).
std::string gnuplot_quote(const std::string& s);

// Draws one panel per task, one colour per method, mean lines over shaded +/- 1 std bands,
// into a .png (pngcairo) or .svg file. gnuplot runs without a shell, in a private folder,
// and every label is quoted for it, so no name a user gave can run a command. Throws when
// gnuplot is missing or fails.
void draw_with_gnuplot(const std::vector<Curve>& curves, const std::filesystem::path& out,
                       const std::string& x_label, const std::string& y_label);

// Episodes until the mean (over seeds) of y first reaches each milestone, per task and
// method; the paper's Table 1 form. A cell is -1 when a milestone is never reached.
struct MilestoneRow {
  std::string task, method;
  int seeds = 0;
  std::vector<double> episodes;
};
std::vector<MilestoneRow> milestone_table(const std::vector<RunRecord>& runs, const std::string& y_column,
                                          const std::vector<double>& milestones);

}  // namespace xplore::kernel
