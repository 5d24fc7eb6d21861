// SPDX-License-Identifier: MIT
// Reading sweep files into runs, and the status files that say where each run stands.
#include "sweep.h"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>
#include <toml++/toml.h>

#include "manifest.h"
#include "suggest.h"

namespace fs = std::filesystem;

namespace xplore::kernel {
namespace {

std::string at(const toml::source_region& r) {
  std::ostringstream os;
  os << (r.path ? *r.path : std::string("?")) << ":" << r.begin.line << ":" << r.begin.column << ": ";
  return os.str();
}

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '\n') out += "\\n";
    else out += c;
  }
  return out + "\"";
}

// A value in TOML syntax, tables inline, so that --set reads it back as it was written.
std::string value_text(const toml::node& n) {
  if (auto* s = n.as_string()) return quoted(s->get());
  if (auto* i = n.as_integer()) return std::to_string(i->get());
  if (auto* b = n.as_boolean()) return b->get() ? "true" : "false";
  if (auto* d = n.as_floating_point()) {
    char buffer[64];
    const auto end = std::to_chars(buffer, buffer + sizeof buffer, d->get()).ptr;  // shortest exact form
    std::string t(buffer, end);
    if (t.find_first_of(".eEn") == std::string::npos) t += ".0";  // stays a float
    return t;
  }
  if (auto* a = n.as_array()) {
    std::string out = "[";
    for (std::size_t k = 0; k < a->size(); ++k) out += (k ? ", " : "") + value_text(*a->get(k));
    return out + "]";
  }
  if (auto* t = n.as_table()) {
    std::string out = "{";
    bool first = true;
    for (auto&& [k, v] : *t) {
      out += (first ? " " : ", ") + std::string(k.str()) + " = " + value_text(v);
      first = false;
    }
    return out + (first ? "}" : " }");
  }
  throw ManifestError(at(n.source()) + "dates and times are not manifest values");
}

// Part of a run label: letters, digits, '.', '-' and '_' only.
std::string label_part(std::string s) {
  for (char& c : s)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '-' && c != '_') c = '-';
  return s;
}

struct Choice {
  std::string label;
  std::vector<std::string> overrides;
};

// key = value entries of a variant table: "section.key" = value, or section = { ... }
std::vector<std::string> overrides_of(const toml::table& t) {
  std::vector<std::string> out;
  for (auto&& [k, v] : t) out.push_back(std::string(k.str()) + "=" + value_text(v));
  return out;
}

// A table's entries in the order the file lists them (toml++ iterates in key order): the
// variants and axes run in the order their author wrote them
std::vector<std::pair<const toml::key*, const toml::node*>> in_file_order(const toml::table& t) {
  std::vector<std::pair<const toml::key*, const toml::node*>> entries;
  for (auto&& [k, v] : t) entries.emplace_back(&k, &v);
  std::stable_sort(entries.begin(), entries.end(), [](const auto& a, const auto& b) {
    const toml::source_position x = a.first->source().begin, y = b.first->source().begin;
    return x.line != y.line ? x.line < y.line : x.column < y.column;
  });
  return entries;
}

const toml::table& table_at(const toml::table& parent, const std::string& key, const std::string& what) {
  const toml::node* n = parent.get(key);
  if (!n->is_table()) throw ManifestError(at(n->source()) + what + " must be a table");
  return *n->as_table();
}

}  // namespace

Sweep load_sweep(const fs::path& file, const SweepOverrides& cli) {
  toml::table root;
  try {
    root = toml::parse_file(file.string());
  } catch (const toml::parse_error& e) {
    throw ManifestError(at(e.source()) + "TOML syntax error: " + std::string(e.description()));
  } catch (const std::exception& e) {
    throw ManifestError(file.string() + ": cannot read the sweep file");
  }
  if (!root.contains("sweep")) throw ManifestError(file.string() + ": not a sweep file (no [sweep] table)");
  const toml::table& sw = table_at(root, "sweep", "'sweep'");
  const std::vector<std::string> known = {"name", "base", "output", "seeds", "variants", "axes", "grid"};
  for (auto&& [k, v] : sw)
    if (std::find(known.begin(), known.end(), std::string(k.str())) == known.end())
      throw ManifestError(at(k.source()) + "unknown key 'sweep." + std::string(k.str()) +
                          "' (a sweep has name, base, output, seeds, variants, axes and grid)");

  Sweep s;
  s.file = file;
  const fs::path here = fs::absolute(file).parent_path();
  auto string_key = [&](const char* key, const std::string& fallback) {
    const toml::node* n = sw.get(key);
    if (!n) return fallback;
    if (!n->is_string()) throw ManifestError(at(n->source()) + "sweep." + key + " must be a string");
    return n->as_string()->get();
  };
  s.name = string_key("name", "");
  if (s.name.empty() || label_part(s.name) != s.name)
    throw ManifestError(at(sw.source()) + "sweep.name is needed: a folder name of letters, digits, '.', '-' and '_'");
  const std::string base = string_key("base", "");
  s.base = base.empty() ? fs::absolute(file) : here / base;
  if (!fs::exists(s.base)) throw ManifestError(at(sw.get("base")->source()) + "base manifest " + s.base.string() + " not found");
  const fs::path output = cli.output.empty() ? fs::path(string_key("output", "runs")) : cli.output;
  s.dir = (output.is_absolute() ? output : here / output) / s.name;

  std::vector<std::int64_t> seeds;
  if (const toml::node* n = sw.get("seeds")) {
    const auto* a = n->as_array();
    if (!a || a->empty()) throw ManifestError(at(n->source()) + "sweep.seeds must be a non-empty list of integers");
    for (auto&& v : *a) {
      if (!v.is_integer() || v.as_integer()->get() < 0) throw ManifestError(at(v.source()) + "a seed must be an integer >= 0");
      seeds.push_back(v.as_integer()->get());
    }
  } else {
    seeds = {1};
  }
  if (!cli.seeds.empty()) seeds = cli.seeds;

  // the variants, then each named axis, then the grid: every combination
  std::vector<Choice> choices = {{"", {}}};
  auto cross_axis = [&](const toml::table& axis, const std::string& where, const std::vector<std::string>& only = {}) {
    std::vector<Choice> crossed;
    auto entries = in_file_order(axis);
    if (!only.empty()) {
      std::vector<std::string> names;
      std::string known;
      for (const auto& [k, v] : entries) {
        names.emplace_back(k->str());
        known += (known.empty() ? "" : ", ") + names.back();
      }
      for (const std::string& name : only)
        if (std::find(names.begin(), names.end(), name) == names.end())
          throw ManifestError(file.string() + ": --variants: '" + name + "' is not one of " + where +
                              did_you_mean(name, names) + "; it has: " + known);
      std::erase_if(entries, [&](const auto& e) { return std::find(only.begin(), only.end(), e.first->str()) == only.end(); });
    }
    for (const Choice& c : choices)
      for (const auto& [k, v] : entries) {
        const std::string name(k->str());
        if (!v->is_table()) throw ManifestError(at(v->source()) + where + "." + name + " must be a table of overrides");
        Choice d = c;
        if (!d.label.empty()) d.label += '_';
        d.label += label_part(name);
        for (auto& o : overrides_of(*v->as_table())) d.overrides.push_back(std::move(o));
        crossed.push_back(std::move(d));
      }
    if (!crossed.empty()) choices = std::move(crossed);
  };
  if (sw.contains("variants")) {
    cross_axis(table_at(sw, "variants", "sweep.variants"), "sweep.variants", cli.variants);
  } else if (!cli.variants.empty()) {
    throw ManifestError(file.string() + ": --variants: this sweep has no [sweep.variants]");
  }
  if (sw.contains("axes"))
    for (const auto& [name, axis] : in_file_order(table_at(sw, "axes", "sweep.axes"))) {
      const std::string where = "sweep.axes." + std::string(name->str());
      if (!axis->is_table()) throw ManifestError(at(axis->source()) + where + " must be a table of named override sets");
      cross_axis(*axis->as_table(), where);
    }
  if (sw.contains("grid")) {
    for (const auto& [k, v] : in_file_order(table_at(sw, "grid", "sweep.grid"))) {
      const std::string key(k->str());
      const auto* values = v->as_array();
      if (!values || values->empty()) throw ManifestError(at(v->source()) + "sweep.grid." + key + " must be a non-empty list of values");
      if (key.find('.') == std::string::npos) throw ManifestError(at(k->source()) + "a grid key is section.key, e.g. \"learner.lr\"");
      const std::string short_key = key.substr(key.rfind('.') + 1);
      std::vector<Choice> crossed;
      for (const Choice& c : choices)
        for (auto&& value : *values) {
          const std::string text = value_text(value);
          Choice d = c;
          if (!d.label.empty()) d.label += '_';
          d.label += label_part(short_key + "-" + text);
          d.overrides.push_back(key + "=" + text);
          crossed.push_back(std::move(d));
        }
      choices = std::move(crossed);
    }
  }
  for (const Choice& c : choices) {
    const std::string label = c.label.empty() ? s.name : c.label;
    for (std::int64_t seed : seeds) {
      SweepRun r;
      r.index = s.runs.size();
      r.label = label;
      r.seed = seed;
      r.overrides = c.overrides;
      r.overrides.insert(r.overrides.end(), cli.settings.begin(), cli.settings.end());
      r.overrides.push_back("run.output=" + quoted(s.dir.string()));
      r.overrides.push_back("run.name=" + quoted(label));
      r.overrides.push_back("run.seed=" + std::to_string(seed));
      r.dir = s.dir / label / ("seed" + std::to_string(seed));
      const std::string stem = label + "_seed" + std::to_string(seed);
      r.log = s.dir / "logs" / (stem + ".log");
      r.status = s.dir / "status" / stem;
      s.runs.push_back(std::move(r));
    }
  }
  for (std::size_t i = 0; i < s.runs.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (s.runs[i].dir == s.runs[j].dir)
        throw ManifestError(file.string() + ": two runs share the folder " + s.runs[i].dir.string() + " (repeated seeds?)");
  return s;
}

const char* to_string(RunState s) {
  switch (s) {
    case RunState::pending: return "pending";
    case RunState::running: return "running";
    case RunState::interrupted: return "interrupted";
    case RunState::failed: return "failed";
    case RunState::done: return "done";
  }
  return "?";
}

namespace {

// True while a process exists and is not a zombie (killed, not yet reaped).
bool process_alive(pid_t pid) {
  if (kill(pid, 0) != 0 && errno != EPERM) return false;
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (!std::getline(stat, line)) return true;  // no /proc: trust kill
  const auto close = line.rfind(')');
  return close == std::string::npos || close + 2 >= line.size() || line[close + 2] != 'Z';
}

std::string host_name() {
  char name[256] = "";
  gethostname(name, sizeof name - 1);
  return name;
}

}  // namespace

RunState run_state(const SweepRun& run) {
  std::ifstream in(run.status);
  std::string word;
  if (!(in >> word)) return RunState::pending;
  if (word == "done") return RunState::done;
  if (word == "failed") return RunState::failed;
  if (word == "running") {
    long pid = 0;
    std::string host;
    in >> pid >> host;
    if (host != host_name()) return RunState::running;  // another node: trust the file
    return pid > 0 && process_alive(static_cast<pid_t>(pid)) ? RunState::running : RunState::interrupted;
  }
  return RunState::pending;
}

void write_status(const SweepRun& run, RunState state, int exit_code) {
  fs::create_directories(run.status.parent_path());
  const fs::path partial = run.status.string() + ".partial";
  {
    std::ofstream out(partial, std::ios::trunc);
    const long long now = static_cast<long long>(std::time(nullptr));
    if (state == RunState::running) out << "running " << getpid() << " " << host_name() << " " << now << "\n";
    else if (state == RunState::done) out << "done " << now << "\n";
    else out << "failed " << exit_code << " " << now << "\n";
  }
  fs::rename(partial, run.status);
}

}  // namespace xplore::kernel
