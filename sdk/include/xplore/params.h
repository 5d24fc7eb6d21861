// SPDX-License-Identifier: MIT
// Parameter schemas that components declare, and the validated values they receive.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

namespace xplore {

class Params;

enum class ParamType { boolean, integer, real, string, table };

// Name of a type as a manifest author reads it ("integer", "float", ...).
const char* param_type_name(ParamType t);

// A table value is itself a Params (e.g. the learner settings of QXplore's Qx).
using ParamValue = std::variant<bool, std::int64_t, double, std::string, std::shared_ptr<const Params>>;

// One declared parameter: its name, type, default, bounds and the line of documentation
// that `xplore plugins` prints.
struct ParamSpec {
  std::string name;
  ParamType type = ParamType::real;
  ParamValue default_value;
  std::optional<double> min, max;          // inclusive bounds for integer and real
  std::vector<std::string> choices;        // allowed values for a string, if any
  std::string doc;

  ParamSpec& range(double lo, double hi) { min = lo; max = hi; return *this; }
  ParamSpec& at_least(double lo) { min = lo; return *this; }
  ParamSpec& one_of(std::vector<std::string> c) { choices = std::move(c); return *this; }
};

// The ordered list of a component's parameters.
class ParamSchema {
 public:
  ParamSpec& add_bool(std::string name, bool def, std::string doc);
  ParamSpec& add_int(std::string name, std::int64_t def, std::string doc);
  ParamSpec& add_real(std::string name, double def, std::string doc);
  ParamSpec& add_string(std::string name, std::string def, std::string doc);
  // A free-form table, validated by whoever consumes it.
  ParamSpec& add_table(std::string name, std::string doc);
  // A spec declared elsewhere (another schema's); throws on a name declared twice.
  ParamSpec& add_spec(ParamSpec spec);

  const std::vector<ParamSpec>& specs() const { return specs_; }
  const ParamSpec* find(const std::string& name) const;

 private:
  std::vector<ParamSpec> specs_;
};

// Where a value came from, so errors can point into the manifest.
struct SourceRef {
  std::string file;  // empty for defaults and values set in code
  int line = 0;
  int column = 0;
  std::string describe() const;  // "file:line:column", or "(default)"
};

// Thrown by a component for a parameter it rejects; the kernel adds the manifest location.
class ParamError : public std::runtime_error {
 public:
  ParamError(std::string key, const std::string& message)
      : std::runtime_error(message), key_(std::move(key)) {}
  ~ParamError() override;  // out of line: the type's identity lives in libxplore_sdk
  const std::string& key() const { return key_; }

 private:
  std::string key_;
};

// Validated values, one per schema entry (defaults filled in), each with its source.
class Params {
 public:
  struct Entry {
    ParamValue value;
    SourceRef source;
  };

  void set(const std::string& key, ParamValue value, SourceRef source = {});
  bool has(const std::string& key) const { return values_.count(key) != 0; }

  // Typed reads; a missing key or a wrong type throws ParamError naming the key.
  bool get_bool(const std::string& key) const;
  std::int64_t get_int(const std::string& key) const;
  double get_real(const std::string& key) const;  // integers are widened
  const std::string& get_string(const std::string& key) const;
  const Params& get_table(const std::string& key) const;

  const SourceRef& source(const std::string& key) const;
  const std::map<std::string, Entry>& entries() const { return values_; }
  // Where the table itself was written in the manifest.
  SourceRef origin;

 private:
  const Entry& at(const std::string& key) const;
  std::map<std::string, Entry> values_;
};

// Fills defaults for every schema entry that `given` lacks; checks types and bounds of
// what it has. Unknown keys are not checked here (the kernel does, with suggestions).
// Throws ParamError on the first bad value.
Params apply_schema(const ParamSchema& schema, const Params& given);

// Renders a value for listings and resolved manifests (TOML syntax).
std::string format_param_value(const ParamValue& v);

}  // namespace xplore
