// SPDX-License-Identifier: MIT
// posix_spawnp with pipes: no shell between the kernel and its helper programs.
#include "subprocess.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

extern char** environ;

namespace xplore::kernel {
namespace {

void close_fd(int& fd) {
  if (fd >= 0) ::close(fd);
  fd = -1;
}

// Writes all of `size` bytes with SIGPIPE blocked in this thread, so a program that
// stopped reading gives EPIPE instead of killing the kernel.
bool write_all(int fd, const char* p, std::size_t size) {
  sigset_t pipe_signal, old;
  sigemptyset(&pipe_signal);
  sigaddset(&pipe_signal, SIGPIPE);
  pthread_sigmask(SIG_BLOCK, &pipe_signal, &old);
  bool ok = true;
  while (size > 0) {
    const ssize_t n = ::write(fd, p, size);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      ok = false;
      break;
    }
    p += n;
    size -= static_cast<std::size_t>(n);
  }
  if (!ok) {  // take the SIGPIPE this write raised before unblocking it
    const timespec zero{0, 0};
    while (sigtimedwait(&pipe_signal, nullptr, &zero) > 0) {
    }
  }
  pthread_sigmask(SIG_SETMASK, &old, nullptr);
  return ok;
}

}  // namespace

bool on_path(const std::string& program) {
  auto executable = [](const std::string& f) {
    struct stat st{};
    return ::stat(f.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(f.c_str(), X_OK) == 0;
  };
  if (program.find('/') != std::string::npos) return executable(program);
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "/usr/bin:/bin";
  std::size_t start = 0;
  for (;;) {
    const auto colon = dirs.find(':', start);
    std::string dir = dirs.substr(start, colon == std::string::npos ? std::string::npos : colon - start);
    if (dir.empty()) dir.assign(1, '.');
    dir += '/';
    dir += program;
    if (executable(dir)) return true;
    if (colon == std::string::npos) return false;
    start = colon + 1;
  }
}

Subprocess::Subprocess(const std::vector<std::string>& argv, Options options) {
  if (argv.empty()) throw std::invalid_argument("Subprocess: no program");
  if (options.pipe_stdin && options.capture_output)
    throw std::invalid_argument("Subprocess: feeding standard input while capturing output could deadlock");
  int in[2] = {-1, -1}, out[2] = {-1, -1};
  if (options.pipe_stdin && ::pipe2(in, O_CLOEXEC) != 0) throw std::runtime_error("cannot make a pipe for " + argv[0]);
  if (options.capture_output && ::pipe2(out, O_CLOEXEC) != 0) {
    close_fd(in[0]);
    close_fd(in[1]);
    throw std::runtime_error("cannot make a pipe for " + argv[0]);
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  if (options.pipe_stdin) posix_spawn_file_actions_adddup2(&actions, in[0], STDIN_FILENO);
  if (options.capture_output) {
    posix_spawn_file_actions_adddup2(&actions, out[1], STDOUT_FILENO);
    posix_spawn_file_actions_adddup2(&actions, out[1], STDERR_FILENO);
  }
  if (options.cwd) posix_spawn_file_actions_addchdir_np(&actions, options.cwd->c_str());
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const int rc = posix_spawnp(&pid_, argv[0].c_str(), &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close_fd(in[0]);
  close_fd(out[1]);
  stdin_fd_ = in[1];
  output_fd_ = out[0];
  if (rc != 0) {
    close_fd(stdin_fd_);
    close_fd(output_fd_);
    pid_ = -1;
    throw std::runtime_error("cannot run " + argv[0] + ": " + std::strerror(rc));
  }
}

Subprocess::~Subprocess() {
  if (!waited_ && pid_ > 0) wait();
}

bool Subprocess::write(const void* data, std::size_t size) {
  if (stdin_fd_ < 0) return false;
  return write_all(stdin_fd_, static_cast<const char*>(data), size);
}

int Subprocess::wait() {
  if (waited_) return status_;
  close_fd(stdin_fd_);
  if (output_fd_ >= 0) {
    char buf[4096];
    for (;;) {
      const ssize_t n = ::read(output_fd_, buf, sizeof buf);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) break;
      output_.append(buf, static_cast<std::size_t>(n));
    }
    close_fd(output_fd_);
  }
  int status = 0;
  while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
  }
  waited_ = true;
  status_ = WIFEXITED(status) ? WEXITSTATUS(status) : WIFSIGNALED(status) ? 128 + WTERMSIG(status) : 1;
  return status_;
}

int run_program(const std::vector<std::string>& argv, std::string& output,
                const std::optional<std::filesystem::path>& cwd) {
  Subprocess p(argv, {.pipe_stdin = false, .capture_output = true, .cwd = cwd});
  const int status = p.wait();
  output = p.output();
  return status;
}

}  // namespace xplore::kernel
