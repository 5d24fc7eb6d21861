// SPDX-License-Identifier: MIT
// libFuzzer target: the checkpoint reader on arbitrary bytes.
//
// Each input is parsed twice: as it is, and with its last four bytes replaced by the
// CRC-32 of the rest, so the fuzzer reaches the entry table instead of stopping at the
// checksum. Where a parse succeeds, every typed getter is called on the names a real
// checkpoint has (and a few others), at the top level and through a scope. ArchiveError
// is the one exception allowed; anything else, or a sanitizer report, is a finding.
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <vector>

#include "xplore/archive.h"
#include "xplore/rng.h"

using namespace xplore;

namespace {

template <typename F>
void quietly(F&& f) {
  try {
    f();
  } catch (const ArchiveError&) {
  }
}

void read_everything(const ArchiveReader& r, const std::string& name) {
  quietly([&] { (void)r.has(name); });
  quietly([&] { (void)r.get_u64(name); });
  quietly([&] { (void)r.get_f64(name); });
  quietly([&] { (void)r.get_string(name); });
  quietly([&] { (void)r.get_float_vector(name); });
  quietly([&] { (void)r.get_double_vector(name); });
  quietly([&] {
    Rng rng(1);
    r.get_rng(name, rng);
  });
  for (std::size_t n : {0, 1, 3}) {
    std::vector<float> f(n);
    std::vector<double> d(n);
    std::vector<std::uint64_t> u(n);
    quietly([&] { r.get_floats(name, f); });
    quietly([&] { r.get_doubles(name, d); });
    quietly([&] { r.get_u64s(name, u); });
  }
}

void exercise(std::span<const std::uint8_t> bytes) {
  ArchiveReader r;
  try {
    r = ArchiveReader::parse(bytes);
  } catch (const ArchiveError&) {
    return;
  }
  static const char* const names[] = {"kernel/step", "kernel/episodes", "kernel/recent_returns", "kernel/wall_seconds",
                                      "kernel/warmup_rng", "actor0/obs", "learner/q1", "a", ""};
  for (const char* n : names) read_everything(r, n);
  const ArchiveReader kernel = r.scope("kernel");
  for (const char* n : {"step", "recent_returns", "warmup_rng"}) read_everything(kernel, n);
  read_everything(kernel.scope("nested"), "x");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  exercise({data, size});
  if (size >= 4) {
    std::vector<std::uint8_t> fixed(data, data + size);
    const std::uint32_t crc = crc32({fixed.data(), size - 4});
    std::memcpy(fixed.data() + size - 4, &crc, 4);
    exercise(fixed);
  }
  return 0;
}
