// SPDX-License-Identifier: MIT
// Run folders: atomic file writes, metrics rows and the log.
#include "run_store.h"

#include <fcntl.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <map>
#include <stdexcept>

namespace fs = std::filesystem;

namespace xplore::kernel {

RunStore::RunStore(fs::path dir, Mode mode, std::int64_t resume_step) : dir_(std::move(dir)) {
  const bool has_run = fs::exists(dir_ / "metrics.csv") || fs::exists(dir_ / "manifest.resolved.toml");
  if (mode == Mode::create && has_run)
    throw std::runtime_error("run folder " + dir_.string() +
                             " already holds a run; pass --force to replace it, `xplore resume` it, or choose another "
                             "run.name or seed");
  if (mode == Mode::replace && has_run) {
    for (const char* f : {"metrics.csv", "manifest.resolved.toml", "log.txt"}) fs::remove(dir_ / f);
    fs::remove_all(dir_ / "checkpoints");
  }
  if (mode == Mode::resume && resume_step == 0) {
    // a resume from step 0 over checkpoints means none of them could be read: starting
    // over would throw away the run's metrics, so refuse and leave the folder as it is
    std::error_code ec;
    std::size_t unreadable = 0;
    for (const auto& e : fs::directory_iterator(dir_ / "checkpoints", ec))
      if (e.path().extension() == ".ckpt") ++unreadable;
    if (unreadable > 0)
      throw std::runtime_error("none of the " + std::to_string(unreadable) + " checkpoints in " +
                               (dir_ / "checkpoints").string() +
                               " can be read (each reason is above); nothing was changed. Resuming would start the "
                               "run over from step 0 and drop its metrics: move the checkpoints away to do that");
  }
  fs::create_directories(dir_);
  if (mode == Mode::resume) {
    // keep the header and the rows up to the checkpoint's step; later rows are redone
    std::FILE* old = std::fopen((dir_ / "metrics.csv").c_str(), "r");
    std::string kept;
    if (old) {
      char line[1 << 16];
      bool header = true;
      while (std::fgets(line, sizeof line, old)) {
        if (header) {
          std::string h(line);
          if (!h.empty() && h.back() == '\n') h.pop_back();
          for (std::size_t start = 0;;) {
            const auto comma = h.find(',', start);
            columns_.push_back(h.substr(start, comma - start));
            if (comma == std::string::npos) break;
            start = comma + 1;
          }
          kept += line;
          header = false;
          continue;
        }
        if (std::atoll(line) <= resume_step) kept += line;
      }
      std::fclose(old);
    }
    write_file("metrics.csv", kept);
    metrics_ = std::fopen((dir_ / "metrics.csv").c_str(), "a");
    log_ = std::fopen((dir_ / "log.txt").c_str(), "a");
  } else {
    metrics_ = std::fopen((dir_ / "metrics.csv").c_str(), "w");
    log_ = std::fopen((dir_ / "log.txt").c_str(), "w");
  }
  if (!metrics_ || !log_) throw std::runtime_error("cannot write into run folder " + dir_.string());
  if (mode == Mode::replace)
    for (const auto& e : fs::directory_iterator(dir_))
      if (e.path().filename().string().rfind("events.out.tfevents.", 0) == 0) fs::remove(e.path());
  events_ = std::make_unique<EventWriter>(dir_, mode == Mode::resume ? resume_step : -1);
}

RunStore::~RunStore() {
  if (metrics_) std::fclose(metrics_);
  if (log_) std::fclose(log_);
}

void RunStore::write_file(const std::string& name, const std::string& content) const {
  const fs::path final_path = dir_ / name;
  const fs::path tmp = dir_ / (name + ".tmp");
  fs::create_directories(final_path.parent_path());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) throw std::runtime_error("cannot write " + tmp.string());
  std::size_t done = 0;
  while (done < content.size()) {
    const ssize_t n = ::write(fd, content.data() + done, content.size() - done);
    if (n <= 0) {
      ::close(fd);
      throw std::runtime_error("write failed for " + tmp.string());
    }
    done += static_cast<std::size_t>(n);
  }
  ::fsync(fd);
  ::close(fd);
  fs::rename(tmp, final_path);
  // the rename itself must reach the disk too
  if (const int dfd = ::open(final_path.parent_path().c_str(), O_RDONLY | O_DIRECTORY); dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

void RunStore::append_metrics(const std::vector<std::pair<std::string, double>>& row) {
  if (columns_.empty()) {
    for (std::size_t i = 0; i < row.size(); ++i) {
      columns_.push_back(row[i].first);
      std::fprintf(metrics_, "%s%s", i ? "," : "", row[i].first.c_str());
    }
    std::fprintf(metrics_, "\n");
  }
  std::map<std::string, double> values(row.begin(), row.end());
  for (std::size_t i = 0; i < columns_.size(); ++i) {
    if (i) std::fputc(',', metrics_);
    auto it = values.find(columns_[i]);
    if (it == values.end() || std::isnan(it->second)) continue;
    std::fprintf(metrics_, "%.9g", it->second);
  }
  std::fputc('\n', metrics_);
  std::fflush(metrics_);

  const auto step = static_cast<std::int64_t>(values["step"]);
  const double wall = std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  for (const auto& [name, value] : row)
    if (name != "step" && !std::isnan(value)) events_->add_scalar(name, step, static_cast<float>(value), wall);
  events_->flush();
}

void RunStore::log(const std::string& line) {
  std::fprintf(log_, "%s\n", line.c_str());
  std::fflush(log_);
}

}  // namespace xplore::kernel
