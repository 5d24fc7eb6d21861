// SPDX-License-Identifier: MIT
// The build and machine facts of provenance.h, read from the compiler's macros,
// /proc/cpuinfo and uname.
#include "provenance.h"

#include <sys/utsname.h>

#include <fstream>
#include <thread>

#include "xplore/nn/isa.h"
#include "xplore/version.h"

namespace xplore::kernel {
namespace {

// The first "model name" of /proc/cpuinfo, or "unknown".
std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("model name", 0) != 0) continue;
    const auto colon = line.find(':');
    if (colon != std::string::npos) return line.substr(line.find_first_not_of(' ', colon + 1));
  }
  return "unknown";
}

// The vector extensions this CPU reports that the matrix kernels care about.
std::string cpu_vector_flags() {
  std::ifstream in("/proc/cpuinfo");
  std::string flags;
  for (std::string line; std::getline(in, line);)
    if (line.rfind("flags", 0) == 0) {
      flags.assign(1, ' ');
      flags += line.substr(line.find(':') + 1);
      flags += ' ';
      break;
    }
  std::string out;
  for (const char* f : {"avx512f", "avx2", "fma"})
    if (flags.find(std::string(" ") + f + " ") != std::string::npos) {
      if (!out.empty()) out += ' ';
      out += f;
    }
  return out.empty() ? "none of avx512f, avx2, fma" : out;
}

}  // namespace

std::vector<std::pair<std::string, std::string>> provenance() {
  std::vector<std::pair<std::string, std::string>> p;
  p.emplace_back("version", std::string("xplore ") + kSdkVersion + " (SDK " + kSdkVersion + ", ABI " +
                                std::to_string(kAbiVersion) + ", " + kToolchainTag + ")");
  p.emplace_back("commit", kBuildCommit);
#ifdef NDEBUG
  const std::string assertions = "assertions off";
#else
  const std::string assertions = "assertions on";
#endif
#ifdef __OPTIMIZE__
  const std::string optimised = "optimised";
#else
  const std::string optimised = "not optimised";
#endif
  p.emplace_back("build", std::string("gcc ") + __VERSION__ + ", " + optimised + ", " + assertions);
  // the instruction set of the SDK's kernels, chosen at start-up (XPLORE_ISA may lower it)
  p.emplace_back("isa", nn::isa_description());
  p.emplace_back("cpu", cpu_model() + " (" + cpu_vector_flags() + ")");
  p.emplace_back("cores", std::to_string(std::thread::hardware_concurrency()));
  utsname u{};
  p.emplace_back("host", ::uname(&u) == 0 ? std::string(u.nodename) + ", " + u.sysname + " " + u.release : "unknown");
  return p;
}

std::string provenance_text() {
  std::string out;
  for (const auto& [k, v] : provenance()) out += k + ": " + v + "\n";
  return out;
}

}  // namespace xplore::kernel
