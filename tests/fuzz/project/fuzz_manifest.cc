// SPDX-License-Identifier: MIT
// libFuzzer target: the manifest loader on arbitrary bytes.
//
// The input is written to m.toml in a folder of this process's own, next to a valid
// base.toml it may include. Its lines that start with "#set " (TOML comments) are also
// given as --set overrides. The manifest is loaded, [run] and [trainer] are validated
// against the kernel's schemas and [env], [learner], [explorer] against a schema with a
// parameter of every type, and the resolved manifest must parse again as TOML.
// ManifestError is the one exception allowed; anything else, or a sanitizer report, is a
// finding.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include <toml++/toml.h>

#include "experiment.h"
#include "manifest.h"

namespace fs = std::filesystem;
using namespace xplore;
using namespace xplore::kernel;

namespace {

constexpr const char* kBase = R"(# a valid base the inputs may include
[run]
name = "base"
seed = 1
[trainer]
total_steps = 100
[env]
id = "classic/Pendulum-v1"
[learner]
id = "td3_cem-v1"
hidden = 16
[explorer]
id = "epsilon_greedy-v1"
)";

const fs::path& work_dir() {
  static const fs::path dir = [] {
    const fs::path d = fs::temp_directory_path() / ("xplore_fuzz_manifest_" + std::to_string(::getpid()));
    fs::create_directories(d);
    std::ofstream(d / "base.toml") << kBase;
    std::atexit([] {
      std::error_code ec;
      fs::remove_all(work_dir(), ec);
    });
    return d;
  }();
  return dir;
}

// A schema with a parameter of every type, as a component would declare.
const ParamSchema& component_schema() {
  static const ParamSchema s = [] {
    ParamSchema c;
    c.add_int("hidden", 256, "units").range(1, 8192);
    c.add_real("lr", 1e-3, "learning rate").range(1e-9, 1);
    c.add_real("beta", 0.5, "unbounded");
    c.add_string("policy", "cem", "a choice").one_of({"cem", "actor"});
    c.add_string("label", "", "free text");
    c.add_bool("deterministic", true, "a flag");
    c.add_table("qx", "a table, as QXplore's");
    return c;
  }();
  return s;
}

[[noreturn]] void finding(const std::string& what) {
  std::fprintf(stderr, "fuzz_manifest: %s\n", what.c_str());
  std::fflush(stderr);
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const fs::path file = work_dir() / "m.toml";
  {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out << text;
  }
  std::vector<std::string> overrides;
  for (std::size_t start = 0; start < text.size();) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    const std::string_view line(text.data() + start, end - start);
    if (line.rfind("#set ", 0) == 0) overrides.emplace_back(line.substr(5));
    start = end + 1;
  }
  try {
    const Manifest m = load_manifest(file, overrides);
    std::vector<ResolvedSection> resolved;
    resolved.push_back({"run", "", validate(m.run, run_schema(), "[run]")});
    resolved.push_back({"trainer", "", validate(m.trainer, trainer_schema(), "[trainer]")});
    for (const Section* s : {&m.env, &m.learner, &m.explorer})
      resolved.push_back({s->name, s->id, validate(*s, component_schema(), "[" + s->name + "]")});
    // what the run folder records must read back
    const std::string again = render_resolved(m, resolved);
    try {
      (void)toml::parse(again, std::string_view("manifest.resolved.toml"));
    } catch (const toml::parse_error& e) {
      finding("the resolved manifest does not parse: " + std::string(e.description()) + "\n" + again);
    }
  } catch (const ManifestError&) {
    // the expected outcome for most inputs
  }
  return 0;
}
