// SPDX-License-Identifier: MIT
// Experiment manifests: TOML files with includes and --set overrides, validated against
// the schemas of the kernel and of the components they name.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "xplore/params.h"

namespace xplore::kernel {

// A manifest problem; the message starts with file:line:column where one is known.
class ManifestError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// One top-level table: its values (unvalidated until a schema is applied), the
// component id where it names one, and where it was written.
struct Section {
  std::string name;  // "env", "learner", ...
  std::string id;    // the component id ("" for run and trainer)
  SourceRef id_source;
  Params params;     // every key but `id`
  bool present = false;
};

struct Manifest {
  std::filesystem::path file;  // as given
  std::filesystem::path dir;   // the folder relative paths are resolved against
  Section run, trainer, env, learner, explorer;
  std::vector<std::filesystem::path> plugin_paths;  // [run] plugin_paths, resolved
  bool is_sweep = false;  // the file has a [sweep] table (see sweep.h); its runs start from the rest
};

// Reads a manifest, following `include` (relative to the including file, cycles are an
// error) and applying overrides of the form "section.key=value" (value in TOML syntax;
// a bare word is a string) or "section={inline table}" (replaces the whole section). Checks the top-level layout; values are checked later
// against schemas by `validate`.
Manifest load_manifest(const std::filesystem::path& file, const std::vector<std::string>& overrides);

// Parameters typed on the command line as "key=value" (the value in TOML syntax, a bare
// word a string, as in overrides), for one component: a Section `name` whose keys name
// the overrides they came from. `validate` applies a component's schema to it.
Section parameter_overrides(const std::vector<std::string>& sets, const std::string& name);

// Applies a schema to a section: unknown keys are errors with did-you-mean and the list
// of known keys; types and ranges are checked; defaults filled in. `what` names the
// section in messages, e.g. "[learner] (td3_cem-v1)".
Params validate(const Section& section, const ParamSchema& schema, const std::string& what);

// The resolved manifest as TOML: every section with every parameter, defaults included.
struct ResolvedSection {
  std::string name, id;
  Params params;
};
std::string render_resolved(const Manifest& m, const std::vector<ResolvedSection>& sections);

}  // namespace xplore::kernel
