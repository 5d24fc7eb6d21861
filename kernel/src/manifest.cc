// SPDX-License-Identifier: MIT
// Manifest loading (toml++), includes, overrides and schema validation.
#include "manifest.h"

#include <algorithm>
#include <chrono>
#include <ctime>
#include <set>
#include <sstream>
#include <string_view>

#include <toml++/toml.h>

#include "suggest.h"
#include "xplore/version.h"

namespace fs = std::filesystem;

namespace xplore::kernel {
namespace {

const std::vector<std::string> kTopLevel = {"include", "run", "trainer", "env", "learner", "explorer", "sweep"};

SourceRef ref_of(const toml::source_region& r) {
  SourceRef s;
  s.file = r.path ? *r.path : "";
  s.line = static_cast<int>(r.begin.line);
  s.column = static_cast<int>(r.begin.column);
  if (s.file.rfind("--set", 0) == 0) s.line = s.column = 0;
  return s;
}

std::string at(const toml::source_region& r) { return ref_of(r).describe() + ": "; }

toml::table parse_toml_file(const fs::path& file) {
  try {
    return toml::parse_file(file.string());
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << at(e.source()) << "TOML syntax error: " << e.description();
    throw ManifestError(os.str());
  }
}

// Overlays `top` on `base`: tables merge key by key, anything else replaces. Values are
// moved, not copied: toml++ keeps a node's source position through a move but not a copy,
// and errors about a value name where it was written.
void merge_into(toml::table& base, toml::table&& top) {
  for (auto&& [k, v] : top) {
    auto* existing = base.get(k);
    if (existing && existing->is_table() && v.is_table()) {
      merge_into(*existing->as_table(), std::move(*v.as_table()));
    } else {
      // erase first so the key (and its source position) comes from `top`
      base.erase(k);
      base.insert(k, std::move(v));
    }
  }
}

// Where a value was written: its own position, or its key's where the value has none (a
// table made implicitly, e.g. by a --set override of a section that was not there).
SourceRef where_of(const toml::table& parent, std::string_view key) {
  const auto* n = parent.get(key);
  if (n && n->source().path) return ref_of(n->source());
  for (auto&& [k, v] : parent)
    if (k.str() == key) return ref_of(k.source());
  return {};
}
std::string at(const toml::table& parent, std::string_view key) { return where_of(parent, key).describe() + ": "; }

// Why `p` cannot be read as a manifest: "" when it is a regular file; "not found"; "not a
// regular file" (a folder or a device would read as an empty or endless file); or what the
// system said (a name too long, a file where a folder was expected, ...).
std::string cannot_read(const fs::path& p) {
  std::error_code ec;
  const auto st = fs::status(p, ec);
  if (ec && ec != std::errc::no_such_file_or_directory) return ec.message();
  if (!fs::exists(st)) return "not found";
  if (!fs::is_regular_file(st)) return "not a regular file";
  return "";
}

toml::table load_with_includes(const fs::path& file, std::vector<fs::path>& stack) {
  if (const auto why = cannot_read(file); !why.empty())
    throw ManifestError(file.string() + ": " + (why == "not found" ? "manifest not found" : "cannot read the manifest: " + why));
  std::error_code ec;
  const fs::path canonical = fs::weakly_canonical(file, ec);
  stack.push_back(canonical);
  toml::table here = parse_toml_file(file);
  toml::table result;
  if (auto* inc = here.get("include")) {
    std::vector<std::pair<std::string, toml::source_region>> includes;
    if (auto* s = inc->as_string()) {
      includes.emplace_back(s->get(), s->source());
    } else if (auto* arr = inc->as_array()) {
      for (auto& n : *arr) {
        if (!n.is_string()) throw ManifestError(at(n.source()) + "'include' entries must be strings (file names)");
        includes.emplace_back(n.as_string()->get(), n.source());
      }
    } else {
      throw ManifestError(at(inc->source()) + "'include' must be a file name or a list of file names");
    }
    for (const auto& [name, where] : includes) {
      if (name.empty()) throw ManifestError(at(where) + "include names no file (an empty string)");
      const fs::path target = file.parent_path() / name;
      if (const auto why = cannot_read(target); why == "not found")
        throw ManifestError(at(where) + "included file '" + name + "' not found (looked for " + target.string() + ")");
      else if (why == "not a regular file")
        throw ManifestError(at(where) + "included file '" + name + "' is not a regular file (" + target.string() + ")");
      else if (!why.empty())
        throw ManifestError(at(where) + "included file '" + name + "' cannot be read: " + why);
      // the include that closes a cycle is the one to name
      const fs::path canonical_target = fs::weakly_canonical(target, ec);
      if (auto first = std::find(stack.begin(), stack.end(), canonical_target); first != stack.end()) {
        std::string chain;
        for (auto p = first; p != stack.end(); ++p) chain += p->string() + " -> ";
        throw ManifestError(at(where) + "include cycle: " + chain + canonical_target.string());
      }
      merge_into(result, load_with_includes(target, stack));
    }
    here.erase("include");
  }
  merge_into(result, std::move(here));
  stack.pop_back();
  return result;
}

// The value of an override as the table {v = value}, whose key's source is `source`.
toml::table parse_override_value(const std::string& value, const std::string& source) {
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + value, source);
  } catch (const toml::parse_error& e) {
    // a bare word is a string; what starts like a TOML string, array or table must be one
    if (!value.empty() && std::string_view("\"'[{").find(value.front()) != std::string_view::npos)
      throw ManifestError(source + ": the value is not valid TOML: " + std::string(e.description()));
    parsed = toml::parse("v = \"\"", source);
    parsed.insert_or_assign("v", toml::value<std::string>(value));
  }
  return parsed;
}

void apply_override(toml::table& root, const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ManifestError("--set " + text + ": expected section.key=value");
  const std::string path = text.substr(0, eq);
  const std::string value = text.substr(eq + 1);
  const std::string source = "--set " + text;
  toml::table parsed = parse_override_value(value, source);
  const auto dot = path.find('.');
  if (dot == std::string::npos) {
    // a whole section given as an inline table replaces that section
    if (!parsed.get("v")->is_table())
      throw ManifestError(source + ": expected section.key=value (e.g. learner.lr=3e-4) or section={inline table}");
    const toml::key key(path, parsed.begin()->first.source());
    root.erase(path);
    root.insert(key, std::move(*parsed.get("v")));
    return;
  }
  // walk section.sub.key, creating tables on the way
  toml::table* t = &root;
  std::vector<std::string> parts;
  for (std::size_t start = 0;;) {
    const auto next = path.find('.', start);
    parts.push_back(path.substr(start, next - start));
    if (next == std::string::npos) break;
    start = next + 1;
  }
  for (const auto& p : parts)
    if (p.empty()) throw ManifestError(source + ": expected section.key=value, with no empty name between the dots");
  const auto& where = parsed.begin()->first.source();
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    auto* n = t->get(parts[i]);
    if (!n) {
      // the new key names the override, so errors about it (an unknown section) do too
      t->insert(toml::key(parts[i], where), toml::table{});
      n = t->get(parts[i]);
    }
    if (!n->is_table()) throw ManifestError(source + ": '" + parts[i] + "' is not a table");
    t = n->as_table();
  }
  // the key carries the override's text as its source, so errors name the override
  const toml::key key(parts.back(), where);
  t->erase(parts.back());
  t->insert(key, std::move(*parsed.get("v")));
}

ParamValue to_value(const toml::node& n, const std::string& key);

// Every key of `t` but those in `skip`.
Params to_params(const toml::table& t, const std::string& where, const std::vector<std::string_view>& skip = {}) {
  Params p;
  p.origin = ref_of(t.source());
  for (auto&& [k, v] : t) {
    const std::string key(k.str());
    if (std::find(skip.begin(), skip.end(), key) != skip.end()) continue;
    p.set(key, to_value(v, where + "." + key), ref_of(k.source()));
  }
  return p;
}

ParamValue to_value(const toml::node& n, const std::string& key) {
  if (auto* b = n.as_boolean()) return b->get();
  if (auto* i = n.as_integer()) return static_cast<std::int64_t>(i->get());
  if (auto* d = n.as_floating_point()) return d->get();
  if (auto* s = n.as_string()) return s->get();
  if (auto* t = n.as_table()) return std::make_shared<const Params>(to_params(*t, key));
  throw ManifestError(at(n.source()) + "'" + key + "': arrays and dates are not parameter values here");
}

Section read_section(const toml::table& root, const std::string& name, bool component) {
  Section s;
  s.name = name;
  const auto* node = root.get(name);
  if (!node) return s;
  if (!node->is_table()) throw ManifestError(at(root, name) + "'" + name + "' must be a table ([" + name + "])");
  s.present = true;
  const toml::table& t = *node->as_table();
  if (component) {
    auto* id = t.get("id");
    if (!id) throw ManifestError(at(root, name) + "[" + name + "] needs an 'id' naming the component");
    if (!id->is_string()) throw ManifestError(at(t, "id") + "[" + name + "] id must be a string");
    s.id = id->as_string()->get();
    for (auto&& [k, v] : t)
      if (k.str() == "id") s.id_source = ref_of(k.source());
  }
  std::vector<std::string_view> skip;  // read above and below
  if (component) skip.push_back("id");
  if (name == "run") skip.push_back("plugin_paths");
  s.params = to_params(t, name, skip);
  s.params.origin = where_of(root, name);
  return s;
}

}  // namespace

Manifest load_manifest(const fs::path& file, const std::vector<std::string>& overrides) {
  std::vector<fs::path> stack;
  toml::table root = load_with_includes(file, stack);
  for (const auto& o : overrides) apply_override(root, o);

  for (auto&& [k, v] : root) {
    const std::string key(k.str());
    if (std::find(kTopLevel.begin(), kTopLevel.end(), key) != kTopLevel.end()) continue;
    if (!v.is_table())  // a key written before the first [table] header
      throw ManifestError(at(k.source()) + "unknown top-level key '" + key +
                          "': a key before the first [table] header belongs to no section; put it under [run], "
                          "[trainer], [env], [learner] or [explorer]");
    throw ManifestError(at(k.source()) + "unknown top-level key '" + key + "'" + did_you_mean(key, kTopLevel) +
                        "; a manifest has [run], [trainer], [env], [learner] and [explorer]");
  }

  Manifest m;
  m.file = file;
  std::error_code ec;
  m.dir = fs::absolute(file, ec).parent_path();
  m.run = read_section(root, "run", false);
  m.trainer = read_section(root, "trainer", false);
  m.env = read_section(root, "env", true);
  m.learner = read_section(root, "learner", true);
  m.explorer = read_section(root, "explorer", true);
  m.is_sweep = root.contains("sweep");
  for (const char* required : {"env", "learner", "explorer"})
    if (!root.get(required)) throw ManifestError(file.string() + ": missing the [" + std::string(required) + "] table");

  if (auto* run = root.get("run"); run && run->is_table()) {
    if (auto* pp = run->as_table()->get("plugin_paths")) {
      auto* arr = pp->as_array();
      if (!arr) throw ManifestError(at(*run->as_table(), "plugin_paths") + "plugin_paths must be a list of folders");
      for (auto& n : *arr) {
        if (!n.is_string()) throw ManifestError(at(n.source()) + "plugin_paths entries must be strings");
        fs::path p = n.as_string()->get();
        const auto& src = n.source();
        const fs::path base = src.path && src.path->rfind("--set", 0) != 0 ? fs::absolute(fs::path(*src.path), ec).parent_path() : m.dir;
        m.plugin_paths.push_back(p.is_absolute() ? p : base / p);
      }
    }
  }
  return m;
}

Section parameter_overrides(const std::vector<std::string>& sets, const std::string& name) {
  toml::table t;
  for (const auto& text : sets) {
    const auto eq = text.find('=');
    const std::string key = eq == std::string::npos ? "" : text.substr(0, eq);
    if (key.empty() || key.find('.') != std::string::npos)
      throw ManifestError("--set " + text + ": expected key=value, a parameter of the component (e.g. hidden=64)");
    toml::table parsed = parse_override_value(text.substr(eq + 1), "--set " + text);
    t.erase(key);
    t.insert(toml::key(key, parsed.begin()->first.source()), std::move(*parsed.get("v")));
  }
  Section s;
  s.name = name;
  s.present = !sets.empty();
  s.params = to_params(t, name);
  return s;
}

Params validate(const Section& section, const ParamSchema& schema, const std::string& what) {
  std::vector<std::string> known;
  for (const auto& s : schema.specs()) known.push_back(s.name);
  for (const auto& [key, entry] : section.params.entries()) {
    if (schema.find(key)) continue;
    std::string msg = entry.source.describe() + ": unknown key '" + key + "' in " + what + did_you_mean(key, known);
    msg += "; known keys: ";
    if (known.empty()) msg += "none";
    for (std::size_t i = 0; i < known.size(); ++i) msg += (i ? ", " : "") + known[i];
    throw ManifestError(msg);
  }
  try {
    return apply_schema(schema, section.params);
  } catch (const ParamError& e) {
    throw ManifestError(std::string(e.what()) + " in " + what);
  }
}

std::string render_resolved(const Manifest& m, const std::vector<ResolvedSection>& sections) {
  std::ostringstream os;
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  char stamp[64];
  std::strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  os << "# Resolved by xplore " << kSdkVersion << " from " << m.file.string() << " at " << stamp << "\n";
  os << "# Every parameter is listed, defaults included; running this file reproduces the run.\n";
  for (const auto& s : sections) {
    os << "\n[" << s.name << "]\n";
    if (!s.id.empty()) os << "id = " << format_param_value(s.id) << "\n";
    if (s.name == "run" && !m.plugin_paths.empty()) {
      os << "plugin_paths = [";
      for (std::size_t i = 0; i < m.plugin_paths.size(); ++i) os << (i ? ", " : "") << format_param_value(m.plugin_paths[i].string());
      os << "]\n";
    }
    for (const auto& [k, e] : s.params.entries()) os << k << " = " << format_param_value(e.value) << "\n";
  }
  return os.str();
}

}  // namespace xplore::kernel
