// A run folder on disk: resolved manifest, metrics.csv and the log.
#pragma once

#include <cstdio>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace xplore::kernel {

class RunStore {
 public:
  // Creates `dir` (and parents). Refuses a folder that already holds a run unless
  // `replace` is set, in which case the old run's files are removed.
  RunStore(std::filesystem::path dir, bool replace);
  ~RunStore();
  RunStore(const RunStore&) = delete;
  RunStore& operator=(const RunStore&) = delete;

  const std::filesystem::path& dir() const { return dir_; }

  // Writes a whole file atomically (temporary, fsync, rename).
  void write_file(const std::string& name, const std::string& content) const;

  // One metrics row; the first row fixes the columns. Later rows write the same columns
  // in the same order (a missing value is left empty). Flushed at once.
  void append_metrics(const std::vector<std::pair<std::string, double>>& row);

  // A line for the run's log (log.txt), flushed at once.
  void log(const std::string& line);

 private:
  std::filesystem::path dir_;
  std::FILE* metrics_ = nullptr;
  std::FILE* log_ = nullptr;
  std::vector<std::string> columns_;
};

}  // namespace xplore::kernel
