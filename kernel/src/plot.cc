// SPDX-License-Identifier: MIT
// Aggregation over seeds, gnuplot figures and milestone tables.
#include "plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <stdexcept>

#include <stdlib.h>

#include "subprocess.h"

namespace fs = std::filesystem;

namespace xplore::kernel {
namespace {

struct Series {
  std::vector<double> x, y;
};

// The run's (x, y) points where both are known.
Series points(const RunRecord& r, const std::string& xc, const std::string& yc) {
  const auto x = r.column(xc), y = r.column(yc);
  Series s;
  for (std::size_t i = 0; i < x.size(); ++i)
    if (!std::isnan(x[i]) && !std::isnan(y[i])) {
      s.x.push_back(x[i]);
      s.y.push_back(y[i]);
    }
  return s;
}

// y of a series at x by linear interpolation; NaN outside its range.
double interpolate(const Series& s, double x) {
  if (s.x.empty() || x < s.x.front() || x > s.x.back()) return std::nan("");
  const auto it = std::lower_bound(s.x.begin(), s.x.end(), x);
  const auto i = static_cast<std::size_t>(it - s.x.begin());
  if (s.x[i] == x || i == 0) return s.y[i];
  const double t = (x - s.x[i - 1]) / (s.x[i] - s.x[i - 1]);
  return s.y[i - 1] + t * (s.y[i] - s.y[i - 1]);
}

// Episodes over every actor (env_episodes), or actor 0's in runs written before that
// column existed: a two-actor method's episodes all count as interaction.
std::string episode_column(const RunRecord& r) { return r.has_column("env_episodes") ? "env_episodes" : "episodes"; }

// mean and std across series on the grid of the longest one
Curve combine(const std::string& task, const std::string& method, const std::vector<Series>& series) {
  Curve c{task, method, {}, {}, {}, {}};
  const Series* longest = &series.front();
  for (const auto& s : series)
    if (s.x.size() > longest->x.size()) longest = &s;
  for (double x : longest->x) {
    double sum = 0, sum_sq = 0;
    int n = 0;
    for (const auto& s : series) {
      const double y = interpolate(s, x);
      if (std::isnan(y)) continue;
      sum += y;
      sum_sq += y * y;
      ++n;
    }
    if (n == 0) continue;
    const double mean = sum / n;
    c.x.push_back(x);
    c.mean.push_back(mean);
    c.std.push_back(std::sqrt(std::max(0.0, sum_sq / n - mean * mean)));
    c.seeds.push_back(n);
  }
  return c;
}

}  // namespace

std::vector<double> gaussian_smooth(const std::vector<double>& y, double sigma) {
  if (sigma <= 0) return y;
  const int reach = static_cast<int>(std::ceil(3 * sigma));
  std::vector<double> out(y.size());
  for (int i = 0; i < static_cast<int>(y.size()); ++i) {
    double sum = 0, weight = 0;
    for (int j = std::max(0, i - reach); j <= std::min<int>(static_cast<int>(y.size()) - 1, i + reach); ++j) {
      const double w = std::exp(-0.5 * (i - j) * (i - j) / (sigma * sigma));
      sum += w * y[j];
      weight += w;
    }
    out[i] = sum / weight;
  }
  return out;
}

std::vector<Curve> aggregate(const std::vector<RunRecord>& runs, const std::string& xc, const std::string& yc,
                             double sigma) {
  std::vector<Curve> curves;
  for (const auto& [key, members] : group_by_task_and_method(runs)) {
    std::vector<Series> series;
    for (const auto* r : members) {
      Series s = points(*r, xc, yc);
      if (s.x.empty()) continue;
      s.y = gaussian_smooth(s.y, sigma);
      series.push_back(std::move(s));
    }
    if (!series.empty()) curves.push_back(combine(key.first, key.second, series));
  }
  return curves;
}

void write_curves_csv(const std::vector<Curve>& curves, const fs::path& file) {
  std::ofstream out(file);
  if (!out) throw std::runtime_error("cannot write " + file.string());
  out << "task,method,x,mean,std,seeds\n";
  out.precision(9);
  for (const auto& c : curves)
    for (std::size_t i = 0; i < c.x.size(); ++i)
      out << c.task << ',' << c.method << ',' << c.x[i] << ',' << c.mean[i] << ',' << c.std[i] << ',' << c.seeds[i] << '\n';
}

// A gnuplot single-quoted string: no escapes or substitutions happen inside one, and a
// quote is written twice; control characters (a newline would end the command) become
// spaces. Every label a run or a user supplied goes through here.
std::string gnuplot_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') out += "''";
    else if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) out += ' ';
    else out += c;
  }
  return out + "'";
}

namespace {

// A private folder for gnuplot's files, removed with the object.
struct ScratchDir {
  fs::path path;
  ScratchDir() {
    std::string pattern = (fs::temp_directory_path() / "xplore-plot-XXXXXX").string();
    if (!::mkdtemp(pattern.data())) throw std::runtime_error("cannot make a temporary folder for gnuplot");
    path = pattern;
  }
  ~ScratchDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

}  // namespace

void draw_with_gnuplot(const std::vector<Curve>& curves, const fs::path& out, const std::string& x_label,
                       const std::string& y_label) {
  if (curves.empty()) throw std::runtime_error("nothing to plot");
  if (!on_path("gnuplot")) throw std::runtime_error("drawing " + out.string() + " needs gnuplot (Debian: gnuplot-nox)");
  std::vector<std::string> tasks, methods;
  for (const auto& c : curves) {
    if (std::find(tasks.begin(), tasks.end(), c.task) == tasks.end()) tasks.push_back(c.task);
    if (std::find(methods.begin(), methods.end(), c.method) == methods.end()) methods.push_back(c.method);
  }
  // gnuplot runs in a private folder on files of fixed names, so no path of the user's
  // enters its script; the figure is moved to `out` afterwards
  const ScratchDir scratch;
  const bool svg = out.extension() == ".svg";
  const std::string figure = svg ? "figure.svg" : "figure.png";
  // one data block per curve, in (task, method) order; gnuplot addresses blocks by index
  std::map<std::pair<std::string, std::string>, int> index;
  {
    std::ofstream d(scratch.path / "curves.dat");
    int block = 0;
    for (const auto& c : curves) {
      index[{c.task, c.method}] = block++;
      for (std::size_t i = 0; i < c.x.size(); ++i)
        d << c.x[i] << ' ' << c.mean[i] - c.std[i] << ' ' << c.mean[i] + c.std[i] << ' ' << c.mean[i] << '\n';
      d << "\n\n";
    }
  }
  // x in thousands or millions where it runs that far, so the tick labels stay short
  // (0.5 .. 1.5 with "(millions)" on the axis, not 500000 .. 1.5x10^6, which run together)
  double x_max = 0;
  for (const auto& c : curves)
    for (double v : c.x) x_max = std::max(x_max, std::abs(v));
  struct XUnit {
    double divisor;
    const char* label;
  };
  const XUnit x_unit = x_max >= 1e6 ? XUnit{1e6, " (millions)"} : x_max >= 1e4 ? XUnit{1e3, " (thousands)"} : XUnit{1, ""};
  const std::string x = x_unit.divisor == 1 ? "1" : "($1/" + std::to_string(static_cast<long>(x_unit.divisor)) + ")";
  const int cols = static_cast<int>(std::min<std::size_t>(3, tasks.size()));
  const int rows = static_cast<int>((tasks.size() + cols - 1) / cols);
  const char* palette[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf"};
  {
    std::ofstream s(scratch.path / "plot.gnuplot");
    s << (svg ? "set terminal svg size " : "set terminal pngcairo size ") << 520 * cols << "," << 380 * rows
      << (svg ? " dynamic\n" : " enhanced font 'sans,10'\n");
    s << "set output '" << figure << "'\n";
    // the key under each panel, where no curve runs
    s << "set grid\nset key below horizontal\n";
    s << "set xlabel " << gnuplot_quote(x_label + x_unit.label) << " noenhanced\nset ylabel " << gnuplot_quote(y_label)
      << " noenhanced\n";
    s << "set style fill transparent solid 0.2 noborder\n";
    s << "set multiplot layout " << rows << "," << cols << "\n";
    for (const auto& task : tasks) {
      s << "set title " << gnuplot_quote(task) << " noenhanced\nplot ";
      bool first = true;
      for (std::size_t m = 0; m < methods.size(); ++m) {
        auto it = index.find({task, methods[m]});
        if (it == index.end()) continue;
        const char* colour = palette[m % 8];
        if (!first) s << ", \\\n     ";
        first = false;
        s << "'curves.dat' index " << it->second << " using " << x << ":2:3 with filledcurves lc rgb '" << colour
          << "' notitle, '' index " << it->second << " using " << x << ":4 with lines lw 2 lc rgb '" << colour << "' title "
          << gnuplot_quote(methods[m]) << " noenhanced";
      }
      s << "\n";
    }
    s << "unset multiplot\n";
  }
  std::string messages;
  const int status = run_program({"gnuplot", "plot.gnuplot"}, messages, scratch.path);
  if (status != 0 || !fs::exists(scratch.path / figure))
    throw std::runtime_error("gnuplot failed drawing " + out.string() + " (exit status " + std::to_string(status) + ")" +
                             (messages.empty() ? "" : ":\n" + messages));
  fs::copy_file(scratch.path / figure, out, fs::copy_options::overwrite_existing);
}

std::vector<MilestoneRow> milestone_table(const std::vector<RunRecord>& runs, const std::string& yc,
                                          const std::vector<double>& milestones) {
  std::vector<MilestoneRow> table;
  for (const auto& [key, members] : group_by_task_and_method(runs)) {
    std::vector<Series> series;
    for (const auto* r : members) {
      Series s = points(*r, episode_column(*r), yc);
      if (!s.x.empty()) series.push_back(std::move(s));
    }
    if (series.empty()) continue;
    const Curve c = combine(key.first, key.second, series);
    MilestoneRow row{key.first, key.second, static_cast<int>(series.size()), {}};
    for (double m : milestones) {
      double reached = -1;
      for (std::size_t i = 0; i < c.x.size(); ++i)
        if (c.mean[i] >= m) {
          reached = c.x[i];
          break;
        }
      row.episodes.push_back(reached);
    }
    table.push_back(std::move(row));
  }
  return table;
}

}  // namespace xplore::kernel
