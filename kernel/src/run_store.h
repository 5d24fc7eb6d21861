// SPDX-License-Identifier: MIT
// A run folder on disk: resolved manifest, metrics.csv and the log.
#pragma once

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <utility>
#include <memory>
#include <vector>

#include "tensorboard.h"

namespace xplore::kernel {

class RunStore {
 public:
  enum class Mode {
    create,   // a new run; refuses a folder that already holds one
    replace,  // a new run; removes an old run's files first
    resume,   // an existing run; metrics rows after `resume_step` are dropped
  };
  // Opens the run folder `dir` (created with its parents when new).
  RunStore(std::filesystem::path dir, Mode mode, std::int64_t resume_step = 0);
  ~RunStore();
  RunStore(const RunStore&) = delete;
  RunStore& operator=(const RunStore&) = delete;

  const std::filesystem::path& dir() const { return dir_; }

  // Writes a whole file atomically (temporary, fsync, rename).
  void write_file(const std::string& name, const std::string& content) const;

  // One metrics row; the first row fixes the columns. Later rows write the same columns
  // in the same order (a missing value is left empty). Flushed at once. Every value but
  // "step" also goes to the TensorBoard event file, at the row's step.
  void append_metrics(const std::vector<std::pair<std::string, double>>& row);

  // A line for the run's log (log.txt), flushed at once.
  void log(const std::string& line);

 private:
  std::filesystem::path dir_;
  std::FILE* metrics_ = nullptr;
  std::FILE* log_ = nullptr;
  std::vector<std::string> columns_;
  std::unique_ptr<EventWriter> events_;
};

}  // namespace xplore::kernel
