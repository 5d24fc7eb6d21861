// SPDX-License-Identifier: MIT
// The QXplore paper's extrapolation figure (Fig. "0pred", section "State Novelty from
// Neural Network Function Approximation Error"): ReLU MLPs trained to output 0 on 1-D
// inputs from [-0.75, -0.25] U [0.25, 0.75] until the training MSE is below 1e-7, then
// evaluated over [-2, 2]. Away from the data they do not stay at 0; that extrapolation
// error is the state-novelty signal QXplore's TD error falls back on when reward is flat.
//
//   extrapolation [--out DIR] [--seeds 1,2,3,4,5 | --seeds 1..5] [--max-steps N] ...
//
// Writes DIR/response.csv (x, one column per seed), DIR/summary.csv (per seed: steps,
// MSE, inside max |y|, gap and far mean |y|), DIR/response.png (gnuplot) and prints the
// summary. Exits 1 when a seed hits the step cap before the MSE target (after writing
// what it has, so the failure can be looked at), 2 on a bad option, 3 when gnuplot fails.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "xplore/nn/mlp.h"
#include "xplore/nn/optim.h"
#include "xplore/rng.h"

namespace fs = std::filesystem;
using xplore::Rng;
using xplore::nn::Activation;
using xplore::nn::Adam;
using xplore::nn::AdamConfig;
using xplore::nn::Mlp;

namespace {

// the training intervals: |x| in [kLow, kHigh]
constexpr double kLow = 0.25, kHigh = 0.75;

struct Options {
  fs::path out = "extrapolation_out";
  std::vector<std::uint64_t> seeds = {1, 2, 3, 4, 5};
  long max_steps = 20000;
  int batch = 256;
  float lr = 1e-3f;
  int hidden = 256;
  int layers = 3;            // hidden layers
  double tol = 1e-7;         // training MSE to reach
  int points = 401;          // evaluation grid over [-range, range]
  double range = 2.0;
  int check_points = 1000;   // fixed grid over the training intervals for the final MSE
  long hold = 100;           // consecutive steps the batch MSE must stay under tol
  bool plot = true;
  bool trace = false;        // write DIR/train_seedK.csv (step, batch MSE)
};

const char* kUsage =
    "usage: extrapolation [options]\n"
    "  --out DIR          output folder (default extrapolation_out)\n"
    "  --seeds LIST       seeds, comma separated or A..B (default 1..5)\n"
    "  --max-steps N      Adam steps allowed per seed before giving up (default 20000)\n"
    "  --batch N          inputs sampled per step (default 256)\n"
    "  --lr X             Adam learning rate (default 1e-3)\n"
    "  --hidden N         units per hidden layer (default 256)\n"
    "  --layers N         hidden layers (default 3: 1-256-256-256-1)\n"
    "  --tol X            training MSE to reach (default 1e-7)\n"
    "  --points N         evaluation points over [-2, 2] (default 401)\n"
    "  --hold N           steps in a row the batch MSE must stay under --tol (default 100)\n"
    "  --trace            write DIR/train_seedK.csv: every step's batch MSE\n"
    "  --no-plot          skip gnuplot (CSV and summary only)\n";

std::vector<std::uint64_t> parse_seeds(const std::string& s) {
  std::vector<std::uint64_t> seeds;
  if (const auto dots = s.find(".."); dots != std::string::npos) {
    const auto a = std::stoull(s.substr(0, dots)), b = std::stoull(s.substr(dots + 2));
    if (b < a) throw std::invalid_argument("empty seed range " + s);
    for (auto k = a; k <= b; ++k) seeds.push_back(k);
  } else {
    std::stringstream in(s);
    std::string item;
    while (std::getline(in, item, ',')) seeds.push_back(std::stoull(item));
  }
  if (seeds.empty()) throw std::invalid_argument("no seeds in '" + s + "'");
  return seeds;
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument(a + " needs a value");
      return argv[++i];
    };
    if (a == "--out") o.out = value();
    else if (a == "--seeds") o.seeds = parse_seeds(value());
    else if (a == "--max-steps") o.max_steps = std::stol(value());
    else if (a == "--batch") o.batch = std::stoi(value());
    else if (a == "--lr") o.lr = std::stof(value());
    else if (a == "--hidden") o.hidden = std::stoi(value());
    else if (a == "--layers") o.layers = std::stoi(value());
    else if (a == "--tol") o.tol = std::stod(value());
    else if (a == "--points") o.points = std::stoi(value());
    else if (a == "--hold") o.hold = std::stol(value());
    else if (a == "--trace") o.trace = true;
    else if (a == "--no-plot") o.plot = false;
    else if (a == "-h" || a == "--help") {
      std::cout << kUsage;
      std::exit(0);
    } else
      throw std::invalid_argument("unknown option " + a);
  }
  if (o.max_steps < 1 || o.batch < 1 || o.hidden < 1 || o.layers < 1 || o.points < 2 || o.hold < 1 || !(o.tol > 0) ||
      !(o.lr > 0))
    throw std::invalid_argument("option out of range");
  return o;
}

// mean of y^2 over the rows of a 1-output forward, in double
double mse(std::span<const float> y) {
  double s = 0;
  for (float v : y) s += static_cast<double>(v) * v;
  return s / static_cast<double>(y.size());
}

// |y| over the evaluation grid: max over the training intervals, means off them
struct Stats {
  double inside_max = 0, gap_mean = 0, far_mean = 0, outside_mean = 0;
};

Stats response_stats(const std::vector<float>& x, std::span<const float> y) {
  Stats st;
  double gap = 0, far = 0;
  int n_gap = 0, n_far = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double ax = std::fabs(x[i]), ay = std::fabs(y[i]);
    if (ax >= kLow && ax <= kHigh) st.inside_max = std::max(st.inside_max, ay);
    else if (ax < kLow) gap += ay, ++n_gap;
    else far += ay, ++n_far;
  }
  st.gap_mean = n_gap ? gap / n_gap : 0;
  st.far_mean = n_far ? far / n_far : 0;
  st.outside_mean = n_gap + n_far ? (gap + far) / (n_gap + n_far) : 0;
  return st;
}

struct SeedResult {
  std::uint64_t seed = 0;
  long steps = 0;              // Adam updates made
  long first_under = -1;       // updates made when a batch's MSE first fell under tol
  bool converged = false;
  double batch_mse = 0;        // the last sampled batch's MSE
  double check_mse = 0;        // MSE on the fixed grid over the training intervals
  double seconds = 0;
  std::vector<float> response; // y on the evaluation grid
  Stats trained;
  Stats init;                  // the same figures for the untrained network
};

SeedResult train_one(const Options& o, std::uint64_t seed, const std::vector<float>& check_x,
                     const std::vector<float>& eval_x) {
  const auto start = std::chrono::steady_clock::now();
  SeedResult r;
  r.seed = seed;
  std::vector<int> sizes = {1};
  for (int l = 0; l < o.layers; ++l) sizes.push_back(o.hidden);
  sizes.push_back(1);
  Mlp net(sizes, Activation::relu, Activation::identity);
  Rng root(seed);
  Rng init = root.derive("init"), data = root.derive("data");
  net.init(init);
  r.init = response_stats(eval_x, net.forward(eval_x.data(), static_cast<int>(eval_x.size())));
  Adam adam(net.num_params(), AdamConfig{.lr = o.lr});

  std::vector<float> x(o.batch), dy(o.batch);
  const int check_rows = static_cast<int>(check_x.size());
  std::ofstream trace;
  if (o.trace) {
    trace.open(o.out / ("train_seed" + std::to_string(seed) + ".csv"));
    trace << "step,batch_mse\n";
  }
  long under = 0;  // steps in a row with the batch MSE under tol
  for (long step = 0;; ++step) {
    // fresh inputs uniform on [-0.75, -0.25] U [0.25, 0.75]
    for (float& v : x) {
      const float m = data.uniform(static_cast<float>(kLow), static_cast<float>(kHigh));
      v = data.uniform() < 0.5f ? -m : m;
    }
    std::span<const float> y = net.forward(x.data(), o.batch);
    r.batch_mse = mse(y);
    if (o.trace) trace << step << ',' << r.batch_mse << '\n';
    under = r.batch_mse < o.tol ? under + 1 : 0;
    if (under == 1 && r.first_under < 0) r.first_under = step;
    // converged once the batch MSE has stayed under the target for `hold` steps and the
    // fixed grid over the intervals (the training distribution, densely) agrees
    if (under >= o.hold) {
      r.check_mse = mse(net.forward(check_x.data(), check_rows));
      if (r.check_mse < o.tol) {
        r.converged = true;
        r.steps = step;
        break;
      }
      y = net.forward(x.data(), o.batch);  // the batch's forward again, for backward
    }
    if (step == o.max_steps) {
      r.check_mse = mse(net.forward(check_x.data(), check_rows));
      r.steps = step;
      break;
    }
    // L = mean(y^2): dL/dy = 2 y / B
    for (int i = 0; i < o.batch; ++i) dy[i] = 2.0f * y[i] / static_cast<float>(o.batch);
    net.zero_grad();
    net.backward(dy.data());
    adam.step(net.params(), net.grads());
  }

  std::span<const float> y = net.forward(eval_x.data(), static_cast<int>(eval_x.size()));
  r.response.assign(y.begin(), y.end());
  r.trained = response_stats(eval_x, y);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

void write_csvs(const Options& o, const std::vector<float>& eval_x, const std::vector<SeedResult>& results) {
  {
    std::ofstream out(o.out / "response.csv");
    if (!out) throw std::runtime_error("cannot write " + (o.out / "response.csv").string());
    out << "x";
    for (const auto& r : results) out << ",seed" << r.seed;
    out << "\n";
    char buf[64];
    for (std::size_t i = 0; i < eval_x.size(); ++i) {
      std::snprintf(buf, sizeof buf, "%.6g", eval_x[i]);
      out << buf;
      for (const auto& r : results) {
        std::snprintf(buf, sizeof buf, ",%.9g", r.response[i]);
        out << buf;
      }
      out << "\n";
    }
  }
  std::ofstream out(o.out / "summary.csv");
  if (!out) throw std::runtime_error("cannot write " + (o.out / "summary.csv").string());
  out << "seed,converged,first_under_step,steps,batch_mse,check_mse,inside_max_abs,gap_mean_abs,far_mean_abs,"
         "outside_mean_abs,init_inside_max_abs,init_gap_mean_abs,init_far_mean_abs,seconds\n";
  char buf[256];
  for (const auto& r : results) {
    const Stats& t = r.trained;
    std::snprintf(buf, sizeof buf, "%llu,%d,%ld,%ld,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.3f\n",
                  static_cast<unsigned long long>(r.seed), r.converged ? 1 : 0, r.first_under, r.steps, r.batch_mse,
                  r.check_mse, t.inside_max, t.gap_mean, t.far_mean, t.outside_mean, r.init.inside_max,
                  r.init.gap_mean, r.init.far_mean, r.seconds);
    out << buf;
  }
}

// response.png: the curves (top) and |y| on a log scale (bottom), training intervals shaded
void plot(const Options& o, const std::vector<SeedResult>& results) {
  const fs::path csv = fs::absolute(o.out / "response.csv"), png = fs::absolute(o.out / "response.png"),
                 script = fs::absolute(o.out / "response.gnuplot");
  std::ofstream s(script);
  s << "set terminal pngcairo size 900,900 enhanced font 'sans,10'\n";
  s << "set output '" << png.string() << "'\n";
  s << "set datafile separator ','\nset grid\nset key below horizontal reverse Left width 2\n";
  s << "set xrange [" << -o.range << ":" << o.range << "]\nset lmargin 12\n";
  for (double sign : {-1.0, 1.0})
    s << "set object rect from " << (sign < 0 ? -kHigh : kLow) << ", graph 0 to " << (sign < 0 ? -kLow : kHigh)
      << ", graph 1 behind fillcolor rgb '#d0d0d0' fillstyle solid 0.6 noborder\n";
  s << "set multiplot layout 2,1 title \"" << o.layers << " hidden layers of " << o.hidden
    << " ReLU units trained to f(x) = 0 on [-0.75,-0.25] U [0.25,0.75] (shaded), MSE < " << o.tol << "\"\n";
  const char* palette[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf"};
  auto curves = [&](const char* expr) {
    s << "plot ";
    for (std::size_t k = 0; k < results.size(); ++k) {
      if (k) s << ", \\\n     ";
      s << "'" << csv.string() << "' using 1:(" << expr << "($" << k + 2 << ")) skip 1 with lines lw 2 lc rgb '"
        << palette[k % 8] << "' title 'seed " << results[k].seed << "'";
    }
    s << "\n";
  };
  s << "unset xlabel\nset ylabel 'network output'\n";
  curves("");
  s << "unset key\nset xlabel 'x'\nset logscale y\nset format y '10^{%L}'\nset ylabel '|network output| (log scale)'\n";
  curves("abs");
  s << "unset multiplot\n";
  s.close();
  const std::string cmd = "gnuplot '" + script.string() + "' 2>&1";
  std::FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) throw std::runtime_error("cannot run gnuplot (install gnuplot-nox)");
  std::string messages;
  char buf[512];
  while (std::fgets(buf, sizeof buf, p)) messages += buf;
  const int status = ::pclose(p);
  if (status != 0)
    throw std::runtime_error("gnuplot failed on " + script.string() + (messages.empty() ? "" : ":\n" + messages) +
                             (status == 127 * 256 ? " (is gnuplot-nox installed?)" : ""));
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  try {
    o = parse(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "extrapolation: " << e.what() << "\n" << kUsage;
    return 2;
  }
  fs::create_directories(o.out);

  std::vector<float> eval_x(o.points), check_x;
  for (int i = 0; i < o.points; ++i)
    eval_x[i] = static_cast<float>(-o.range + 2 * o.range * i / (o.points - 1));
  // the fixed check grid: check_points / 2 evenly spaced points on each interval, ends included
  const int half = o.check_points / 2;
  for (double sign : {-1.0, 1.0})
    for (int i = 0; i < half; ++i)
      check_x.push_back(static_cast<float>(sign * (kLow + (kHigh - kLow) * i / (half - 1))));

  std::string arch = "1-";
  for (int l = 0; l < o.layers; ++l) arch += std::to_string(o.hidden) + "-";
  std::printf("MLP %s1 (ReLU), Adam lr %g, %d fresh inputs per step; converged when the batch MSE has stayed under "
              "%g for %ld steps in a row and a fixed grid over the intervals agrees; cap %ld steps\n",
              arch.c_str(), o.lr, o.batch, o.tol, o.hold, o.max_steps);
  std::printf("%5s %6s %6s %10s %10s %11s %10s %10s %10s %10s %6s\n", "seed", "first", "steps", "batch MSE",
              "grid MSE", "inside max", "gap mean", "far mean", "out mean", "init far", "secs");
  std::vector<SeedResult> results;
  bool all_converged = true;
  for (std::uint64_t seed : o.seeds) {
    SeedResult r = train_one(o, seed, check_x, eval_x);
    const Stats& t = r.trained;
    std::printf("%5llu %6ld %6ld %10.3g %10.3g %11.3g %10.3g %10.3g %10.3g %10.3g %6.2f%s\n",
                static_cast<unsigned long long>(seed), r.first_under, r.steps, r.batch_mse, r.check_mse, t.inside_max,
                t.gap_mean, t.far_mean, t.outside_mean, r.init.far_mean, r.seconds,
                r.converged ? "" : "  STEP CAP HIT");
    std::fflush(stdout);
    all_converged = all_converged && r.converged;
    results.push_back(std::move(r));
  }
  std::printf("(first: steps until a batch's MSE first fell under %g; steps: until converged. |output| on %d points "
              "over [-%g, %g]: inside = max over the training intervals, gap = mean over (-0.25, 0.25), far = mean "
              "over |x| > 0.75, out = mean over both; init far = far for the untrained network)\n",
              o.tol, o.points, o.range, o.range);

  try {
    write_csvs(o, eval_x, results);
    if (o.plot) plot(o, results);
  } catch (const std::exception& e) {
    std::cerr << "extrapolation: " << e.what() << "\n";
    return 3;
  }
  std::printf("wrote %s%s\n", (o.out / "response.csv").string().c_str(),
              o.plot ? (", " + (o.out / "response.png").string()).c_str() : "");
  if (!all_converged) {
    std::fprintf(stderr,
                 "extrapolation: FAILED: a seed hit the cap of %ld steps before its training MSE fell below %g "
                 "(see the table above; raise --max-steps or lower --lr)\n",
                 o.max_steps, o.tol);
    return 1;
  }
  return 0;
}
