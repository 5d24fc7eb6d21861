// SPDX-License-Identifier: MIT
// Which instruction set the kernels use: cpuid through GCC's __builtin_cpu_supports (which
// also checks that the OS saves the wide registers), and XPLORE_ISA.
#include "xplore/nn/isa.h"

#include <cstdlib>
#include <stdexcept>
#include <string>

namespace xplore::nn {
namespace {

Isa detect() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx512f")) return Isa::avx512;
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) return Isa::avx2;
#endif
  return Isa::baseline;
}

// what XPLORE_ISA asks for, or the reason it cannot be had
struct Choice {
  Isa isa = Isa::baseline;
  bool forced = false;
  std::string error;
};

Choice choose() {
  Choice c;
  const Isa best = best_supported_isa();
  c.isa = best;
  const char* env = std::getenv("XPLORE_ISA");
  if (!env || !*env) return c;
  const std::string asked = env;
  Isa wanted;
  if (asked == "avx512") wanted = Isa::avx512;
  else if (asked == "avx2") wanted = Isa::avx2;
  else if (asked == "baseline") wanted = Isa::baseline;
  else {
    c.error = "XPLORE_ISA='" + asked + "': expected avx512, avx2 or baseline";
    return c;
  }
  if (static_cast<int>(wanted) > static_cast<int>(best)) {
    c.error = "XPLORE_ISA=" + asked + ": this CPU supports at most " + std::string(isa_name(best));
    return c;
  }
  c.isa = wanted;
  c.forced = true;
  return c;
}

const Choice& choice() {
  static const Choice c = choose();
  if (!c.error.empty()) throw std::runtime_error(c.error);
  return c;
}

}  // namespace

std::string_view isa_name(Isa isa) {
  switch (isa) {
    case Isa::avx512:
      return "avx512";
    case Isa::avx2:
      return "avx2";
    case Isa::baseline:
      break;
  }
  return "baseline";
}

Isa best_supported_isa() {
  static const Isa best = detect();
  return best;
}

Isa active_isa() { return choice().isa; }

std::string isa_description() {
  const Choice& c = choice();
  std::string text(isa_name(c.isa));
  text += " (";
  if (c.forced) text += "XPLORE_ISA=" + std::string(isa_name(c.isa)) + "; ";
  text += "best this CPU supports: " + std::string(isa_name(best_supported_isa())) + ")";
  return text;
}

}  // namespace xplore::nn
