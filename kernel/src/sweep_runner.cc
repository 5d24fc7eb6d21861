// SPDX-License-Identifier: MIT
// The local process pool (fork, exec, waitpid), the Slurm array script, and the sweep table.
#include "sweep_runner.h"

#include <algorithm>
#include <pwd.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "run_reader.h"
#include "shell_quote.h"
#include "subprocess.h"

namespace fs = std::filesystem;

namespace xplore::kernel {
namespace {

std::vector<std::string> run_one_args(const Sweep& sweep, const SweepOptions& o, const std::string& index) {
  std::vector<std::string> args = {o.xplore.string(), "sweep", "run-one", fs::absolute(sweep.file).string(), index,
                                   "--output", fs::absolute(sweep.dir.parent_path()).string()};
  args.insert(args.end(), o.run_args.begin(), o.run_args.end());
  return args;
}

pid_t spawn(const std::vector<std::string>& args) {
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    std::perror("xplore sweep: exec");
    _exit(127);
  }
  return pid;
}

}  // namespace

std::vector<const SweepRun*> runs_to_start(const Sweep& sweep) {
  std::vector<const SweepRun*> out;
  for (const auto& r : sweep.runs) {
    const RunState s = run_state(r);
    if (s != RunState::done && s != RunState::running) out.push_back(&r);
  }
  return out;
}

int run_local(const Sweep& sweep, const SweepOptions& o) {
  const auto todo = runs_to_start(sweep);
  std::printf("sweep %s: %zu runs, %zu to run, %d at a time -> %s\n", sweep.name.c_str(), sweep.runs.size(), todo.size(),
              o.jobs, sweep.dir.c_str());
  std::fflush(stdout);
  using Clock = std::chrono::steady_clock;
  std::map<pid_t, std::pair<const SweepRun*, Clock::time_point>> active;
  std::size_t next = 0;
  int failed = 0, finished = 0;
  while (next < todo.size() || !active.empty()) {
    while (next < todo.size() && static_cast<int>(active.size()) < o.jobs) {
      const SweepRun* r = todo[next++];
      active[spawn(run_one_args(sweep, o, std::to_string(r->index)))] = {r, Clock::now()};
      std::printf("start   %-28s seed %lld\n", r->label.c_str(), static_cast<long long>(r->seed));
      std::fflush(stdout);
    }
    int status = 0;
    const pid_t pid = waitpid(-1, &status, 0);
    if (pid < 0) break;
    const auto it = active.find(pid);
    if (it == active.end()) continue;
    const auto [r, t0] = it->second;
    active.erase(it);
    ++finished;
    const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
    if (!ok) ++failed;
    std::printf("%s %-28s seed %lld  %.0f s  [%d/%zu]%s%s\n", ok ? "done   " : "FAILED ", r->label.c_str(),
                static_cast<long long>(r->seed), seconds, finished, todo.size(), ok ? "" : "  log: ",
                ok ? "" : r->log.c_str());
    std::fflush(stdout);
  }
  return failed;
}

// The run indices of this sweep that Slurm holds (pending or running array tasks of this
// user whose script is this sweep's array.sbatch); false where squeue cannot be asked.
static bool slurm_queued(const fs::path& script, std::set<std::size_t>& queued) {
  if (!on_path("squeue")) return false;
  const passwd* user = ::getpwuid(::getuid());
  if (!user) return false;
  std::string listing;
  if (run_program({"squeue", std::string("--user=") + user->pw_name, "--noheader", "--array", "--format=%K|%o"}, listing) != 0)
    return false;
  std::istringstream lines(listing);
  for (std::string line; std::getline(lines, line);) {
    while (!line.empty() && line.back() == '\r') line.pop_back();
    const auto bar = line.find('|');
    if (bar == std::string::npos || line.substr(bar + 1) != script.string()) continue;
    try {
      queued.insert(std::stoul(line.substr(0, bar)));
    } catch (const std::exception&) {
      // not an array task ("N/A")
    }
  }
  return true;
}

// Whether a run's status file says it runs on another host (the node of an array task).
static bool running_elsewhere(const SweepRun& r) {
  std::ifstream in(r.status);
  std::string word, host;
  long long pid = 0;
  if (!(in >> word >> pid >> host) || word != "running") return false;
  char name[256] = "";
  gethostname(name, sizeof name - 1);
  return host != name;
}

// A value for a #SBATCH line, which ends at its newline: a value holding one would begin a
// line of its own
static const std::string& sbatch_value(const std::string& what, const std::string& value) {
  for (char c : value)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f)
      throw std::invalid_argument(what + " holds a control character (a newline?), which a #SBATCH line cannot: " +
                                  shell_quote(value));
  return value;
}

int submit_slurm(const Sweep& sweep, const SweepOptions& o) {
  const fs::path dir = fs::absolute(sweep.dir / "slurm");
  const fs::path script = dir / "array.sbatch";
  const std::string task_output = (dir / "task-%a.out").string();
  // what the #SBATCH lines will hold is refused before Slurm is asked anything (squeue
  // takes 9 s to say that its controller is down)
  sbatch_value("the sweep name", sweep.name);
  sbatch_value("the sweep folder", task_output);
  for (const auto& a : o.sbatch_args) sbatch_value("--sbatch", a);
  // Slurm's queue first, then the status files: a task that leaves the queue in between has
  // written its final status. Queued tasks are not submitted twice (their runs have no
  // status yet while pending); a run that says it runs on another node but is no longer
  // in the queue was killed with its task (a time limit, a lost node) and goes again,
  // resuming from its checkpoint.
  std::set<std::size_t> queued;
  const bool asked = slurm_queued(script, queued);
  std::vector<const SweepRun*> todo;
  std::size_t held = 0, lost = 0;
  for (const auto& r : sweep.runs) {
    if (queued.count(r.index)) {
      ++held;
      continue;
    }
    const RunState s = run_state(r);
    if (s == RunState::done) continue;
    if (s == RunState::running) {
      if (!asked || !running_elsewhere(r)) continue;
      ++lost;
    }
    todo.push_back(&r);
  }
  if (todo.empty()) {
    std::printf("sweep %s: every run is done, running or queued in Slurm (%zu queued); nothing to submit\n",
                sweep.name.c_str(), held);
    return 0;
  }
  if (!on_path("sbatch")) throw std::runtime_error("--backend slurm needs sbatch on PATH (a Slurm login node)");
  std::string indices;
  for (const SweepRun* r : todo) {
    if (!indices.empty()) indices += ',';
    indices += std::to_string(r->index);
  }
  fs::create_directories(dir);
  {
    std::ofstream out(script, std::ios::trunc);
    out << "#!/bin/bash\n"
        << "# written by xplore sweep: one array task per run; each appends to its own log in ../logs\n"
        << "#SBATCH --job-name=xplore-" << sweep.name << "\n"
        << "#SBATCH --array=" << indices << "\n"
        << "#SBATCH --output=" << task_output << "\n";
    for (const auto& a : o.sbatch_args) out << "#SBATCH " << a << "\n";
    std::string cmd;
    for (const auto& a : run_one_args(sweep, o, "\"$SLURM_ARRAY_TASK_ID\"")) {
      cmd += cmd.empty() ? "" : " ";
      cmd += a.front() == '"' ? a : shell_quote(a);
    }
    out << "exec " << cmd << "\n";
  }
  std::printf("sweep %s: %zu runs to start", sweep.name.c_str(), todo.size());
  if (held) std::printf(" (%zu more queued in Slurm)", held);
  if (lost) std::printf(" (%zu of them marked running but gone from Slurm's queue: resumed from their checkpoints)", lost);
  std::printf(" -> %s\n", script.c_str());
  std::fflush(stdout);
  // no shell: sbatch gets the script's path as it is; --output again on its command line,
  // where a folder with spaces needs no quoting
  Subprocess sbatch({"sbatch", "--output=" + task_output, script.string()}, {});
  return sbatch.wait();
}

void print_sweep_table(const Sweep& sweep) {
  std::map<RunState, int> counts;
  struct Row {
    int runs = 0, done = 0, reached = 0, reached_at_end = 0, with_success = 0;
    std::vector<double> returns;
  };
  std::vector<std::string> order;
  std::map<std::string, Row> rows;
  for (const auto& r : sweep.runs) {
    const RunState s = run_state(r);
    ++counts[s];
    if (!rows.count(r.label)) order.push_back(r.label);
    Row& row = rows[r.label];
    ++row.runs;
    if (s != RunState::done) continue;
    ++row.done;
    try {
      const RunRecord rec = read_run(r.dir);
      const auto ret = rec.column("eval_return");
      if (!ret.empty() && !std::isnan(ret.back())) row.returns.push_back(ret.back());
      const auto success = rec.column("eval_success");
      if (!success.empty() && !std::isnan(success.back())) {
        // reached: in any evaluation (the goal was found); at the end: in the last one
        ++row.with_success;
        if (std::any_of(success.begin(), success.end(), [](double v) { return v >= 0.5; })) ++row.reached;
        if (success.back() >= 0.5) ++row.reached_at_end;
      }
    } catch (const std::exception&) {
      // a done run whose metrics cannot be read shows as done with no figures
    }
  }
  std::printf("\nsweep %s: %zu runs:", sweep.name.c_str(), sweep.runs.size());
  for (RunState s : {RunState::done, RunState::running, RunState::interrupted, RunState::failed, RunState::pending})
    if (counts[s]) std::printf("  %d %s", counts[s], to_string(s));
  std::printf("\n\n  %-28s %6s  %-22s %s\n", "method", "done", "final eval return",
              "reached the goal in an evaluation");
  for (const auto& label : order) {
    const Row& row = rows[label];
    double mean = 0, var = 0;
    for (double v : row.returns) mean += v;
    if (!row.returns.empty()) mean /= static_cast<double>(row.returns.size());
    for (double v : row.returns) var += (v - mean) * (v - mean);
    const double sd = row.returns.size() > 1 ? std::sqrt(var / static_cast<double>(row.returns.size() - 1)) : 0.0;
    char done[32], ret[64] = "-", reached[48] = "-";
    std::snprintf(done, sizeof done, "%d/%d", row.done, row.runs);
    if (!row.returns.empty()) std::snprintf(ret, sizeof ret, "%.1f +/- %.1f", mean, sd);
    if (row.with_success > 0)
      std::snprintf(reached, sizeof reached, "%d of %d seeds (%d at the end)", row.reached, row.with_success,
                    row.reached_at_end);
    std::printf("  %-28s %6s  %-22s %s\n", label.c_str(), done, ret, reached);
  }
  std::printf("\n  runs: %s   plot: xplore plot %s -o fig.png\n", sweep.dir.c_str(), sweep.dir.c_str());
  std::fflush(stdout);
}

}  // namespace xplore::kernel
