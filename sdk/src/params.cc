// SPDX-License-Identifier: MIT
// Parameter schemas, values with their manifest source, and schema application.
#include "xplore/params.h"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace xplore {

ParamError::~ParamError() = default;

const char* param_type_name(ParamType t) {
  switch (t) {
    case ParamType::boolean: return "boolean";
    case ParamType::integer: return "integer";
    case ParamType::real: return "float";
    case ParamType::string: return "string";
    case ParamType::table: return "table";
  }
  return "unknown";
}

std::string SourceRef::describe() const {
  if (file.empty()) return "(default)";
  if (line <= 0) return file;  // e.g. a command-line override
  return file + ":" + std::to_string(line) + ":" + std::to_string(column);
}

ParamSpec& ParamSchema::add_spec(ParamSpec s) {
  if (find(s.name)) throw std::invalid_argument("parameter '" + s.name + "' declared twice");
  specs_.push_back(std::move(s));
  return specs_.back();
}

ParamSpec& ParamSchema::add_bool(std::string name, bool def, std::string doc) {
  return add_spec({std::move(name), ParamType::boolean, def, {}, {}, {}, std::move(doc)});
}
ParamSpec& ParamSchema::add_int(std::string name, std::int64_t def, std::string doc) {
  return add_spec({std::move(name), ParamType::integer, def, {}, {}, {}, std::move(doc)});
}
ParamSpec& ParamSchema::add_real(std::string name, double def, std::string doc) {
  return add_spec({std::move(name), ParamType::real, def, {}, {}, {}, std::move(doc)});
}
ParamSpec& ParamSchema::add_string(std::string name, std::string def, std::string doc) {
  return add_spec({std::move(name), ParamType::string, std::move(def), {}, {}, {}, std::move(doc)});
}
ParamSpec& ParamSchema::add_table(std::string name, std::string doc) {
  return add_spec({std::move(name), ParamType::table, std::make_shared<const Params>(), {}, {}, {}, std::move(doc)});
}

const ParamSpec* ParamSchema::find(const std::string& name) const {
  for (const auto& s : specs_)
    if (s.name == name) return &s;
  return nullptr;
}

void Params::set(const std::string& key, ParamValue value, SourceRef source) {
  values_[key] = Entry{std::move(value), std::move(source)};
}

const Params::Entry& Params::at(const std::string& key) const {
  auto it = values_.find(key);
  if (it == values_.end()) throw ParamError(key, "parameter '" + key + "' is not set");
  return it->second;
}

namespace {
[[noreturn]] void wrong_type(const std::string& key, const char* expected) {
  throw ParamError(key, "parameter '" + key + "' is not a " + expected);
}
}  // namespace

bool Params::get_bool(const std::string& key) const {
  const auto& v = at(key).value;
  if (auto* b = std::get_if<bool>(&v)) return *b;
  wrong_type(key, "boolean");
}
std::int64_t Params::get_int(const std::string& key) const {
  const auto& v = at(key).value;
  if (auto* i = std::get_if<std::int64_t>(&v)) return *i;
  wrong_type(key, "integer");
}
double Params::get_real(const std::string& key) const {
  const auto& v = at(key).value;
  if (auto* d = std::get_if<double>(&v)) return *d;
  if (auto* i = std::get_if<std::int64_t>(&v)) return static_cast<double>(*i);
  wrong_type(key, "number");
}
const std::string& Params::get_string(const std::string& key) const {
  const auto& v = at(key).value;
  if (auto* s = std::get_if<std::string>(&v)) return *s;
  wrong_type(key, "string");
}
const Params& Params::get_table(const std::string& key) const {
  const auto& v = at(key).value;
  if (auto* t = std::get_if<std::shared_ptr<const Params>>(&v)) {
    static const Params empty;
    return *t ? **t : empty;
  }
  wrong_type(key, "table");
}
const SourceRef& Params::source(const std::string& key) const { return at(key).source; }

namespace {

ParamType type_of(const ParamValue& v) {
  switch (v.index()) {
    case 0: return ParamType::boolean;
    case 1: return ParamType::integer;
    case 2: return ParamType::real;
    case 3: return ParamType::string;
    default: return ParamType::table;
  }
}

std::string format_number(double x) {
  std::ostringstream os;
  os.precision(10);
  os << x;
  std::string s = os.str();
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";  // keep it a TOML float
  return s;
}

}  // namespace

std::string format_param_value(const ParamValue& v) {
  switch (v.index()) {
    case 0: return std::get<bool>(v) ? "true" : "false";
    case 1: return std::to_string(std::get<std::int64_t>(v));
    case 2: return format_number(std::get<double>(v));
    case 3: {
      // a TOML basic string: quotes, backslashes and control characters escaped
      std::string out = "\"";
      for (char c : std::get<std::string>(v)) {
        const auto u = static_cast<unsigned char>(c);
        if (c == '"' || c == '\\') {
          out += '\\';
          out += c;
        } else if (c == '\n') {
          out += "\\n";
        } else if (c == '\t') {
          out += "\\t";
        } else if (u < 0x20 || u == 0x7f) {
          char hex[8];
          std::snprintf(hex, sizeof hex, "\\u%04x", u);
          out += hex;
        } else {
          out += c;
        }
      }
      return out + "\"";
    }
    default: {
      const auto& t = std::get<std::shared_ptr<const Params>>(v);
      std::string out = "{";
      bool first = true;
      if (t)
        for (const auto& [k, e] : t->entries()) {
          out += first ? " " : ", ";
          // a key that is not a bare TOML key is written as a string
          const bool bare = !k.empty() && k.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz"
                                                                "0123456789_-") == std::string::npos;
          out += (bare ? k : format_param_value(k)) + " = " + format_param_value(e.value);
          first = false;
        }
      return out + (first ? "}" : " }");
    }
  }
}

Params apply_schema(const ParamSchema& schema, const Params& given) {
  Params out;
  out.origin = given.origin;
  for (const auto& spec : schema.specs()) {
    if (!given.has(spec.name)) {
      out.set(spec.name, spec.default_value, {});
      continue;
    }
    const auto& entry = given.entries().at(spec.name);
    ParamValue value = entry.value;
    const ParamType found = type_of(value);
    const std::string where = entry.source.file.empty() ? "" : entry.source.describe() + ": ";
    // integers are accepted where a float is declared
    if (spec.type == ParamType::real && found == ParamType::integer)
      value = static_cast<double>(std::get<std::int64_t>(value));
    else if (found != spec.type)
      throw ParamError(spec.name, where + "'" + spec.name + "' expects a " + param_type_name(spec.type) + ", found a " +
                                      param_type_name(found) + " (" + format_param_value(value) + ")");
    if (spec.type == ParamType::integer || spec.type == ParamType::real) {
      const double x = spec.type == ParamType::integer ? static_cast<double>(std::get<std::int64_t>(value))
                                                       : std::get<double>(value);
      if (!std::isfinite(x)) throw ParamError(spec.name, where + "'" + spec.name + "' must be finite");
      if ((spec.min && x < *spec.min) || (spec.max && x > *spec.max)) {
        std::ostringstream os;
        os << where << "'" << spec.name << "' = " << format_param_value(value) << " is out of range; expected ";
        if (spec.min && spec.max) os << "a value in [" << *spec.min << ", " << *spec.max << "]";
        else if (spec.min) os << "at least " << *spec.min;
        else os << "at most " << *spec.max;
        throw ParamError(spec.name, os.str());
      }
    }
    if (spec.type == ParamType::string && !spec.choices.empty()) {
      const auto& s = std::get<std::string>(value);
      bool ok = false;
      for (const auto& c : spec.choices) ok = ok || c == s;
      if (!ok) {
        std::string list;
        for (const auto& c : spec.choices) list += (list.empty() ? "\"" : ", \"") + c + "\"";
        throw ParamError(spec.name, where + "'" + spec.name + "' = \"" + s + "\" is not one of " + list);
      }
    }
    out.set(spec.name, std::move(value), entry.source);
  }
  return out;
}

}  // namespace xplore
