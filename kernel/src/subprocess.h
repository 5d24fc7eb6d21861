// SPDX-License-Identifier: MIT
// Running the helper programs the kernel uses (gnuplot, ffmpeg, sbatch) without a shell:
// the program and every argument go to posix_spawnp as they are, so no path, label or
// title a user typed is ever read by /bin/sh.
#pragma once

#include <sys/types.h>

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace xplore::kernel {

// True when `program` names an executable file on PATH (or is a path to one).
bool on_path(const std::string& program);

class Subprocess {
 public:
  struct Options {
    bool pipe_stdin = false;      // write() feeds the program's standard input
    bool capture_output = false;  // stdout and stderr are kept for output() (else inherited)
    std::optional<std::filesystem::path> cwd;  // the program's working directory
  };
  // Starts argv[0] (looked up on PATH) with argv; throws std::runtime_error naming the
  // program when it cannot be started.
  Subprocess(const std::vector<std::string>& argv, Options options);
  ~Subprocess();  // closes its pipes and waits, if wait() was not called
  Subprocess(const Subprocess&) = delete;
  Subprocess& operator=(const Subprocess&) = delete;

  // Writes to the program's standard input; false when it stopped reading.
  bool write(const void* data, std::size_t size);
  // Closes standard input, reads the rest of the output and waits; the exit status
  // (128 + signal when killed, 127 when the program could not be run).
  int wait();
  // What the program wrote to stdout and stderr (with capture_output).
  const std::string& output() const { return output_; }

 private:
  pid_t pid_ = -1;
  int stdin_fd_ = -1, output_fd_ = -1;
  std::string output_;
  bool waited_ = false;
  int status_ = 0;
};

// Runs a program to its end, capturing its output; returns the exit status.
int run_program(const std::vector<std::string>& argv, std::string& output,
                const std::optional<std::filesystem::path>& cwd = std::nullopt);

}  // namespace xplore::kernel
