// SPDX-License-Identifier: MIT
// A component's settings written once: each parameter is bound to a field of its Config
// struct, whose in-class initialiser is the default; the schema (type, range, doc) and
// the reading of validated values into a Config both come from that one declaration.
#pragma once

#include <charconv>
#include <cstdint>
#include <cstdlib>
#include <functional>
#include <limits>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "xplore/params.h"

namespace xplore {

namespace detail {

// A float default as the double a manifest author would write for it (1e-3f -> 0.001,
// not 0.0010000000474974513), so listings and resolved manifests print what the source
// says and reading it back gives the same float.
inline double shortest_double(float x) {
  char text[32];
  const auto end = std::to_chars(text, text + sizeof text - 1, x).ptr;
  *end = '\0';
  return std::strtod(text, nullptr);
}

}  // namespace detail

// The spellings of an enum's values, as add_choice takes them: one table per enum serves
// the schema and every place that writes a value's name (a checkpoint, a log line).
template <class Enum>
using ChoiceNames = std::vector<std::pair<std::string, Enum>>;

// The name `names` gives `value`; "?" for a value the table lacks.
template <class Enum>
const char* choice_name(const ChoiceNames<Enum>& names, Enum value) {
  for (const auto& [name, v] : names)
    if (v == value) return name.c_str();
  return "?";
}

// The schema of a component whose settings are a `Config` (a struct with a default
// initialiser per field, or a defaults object given to the constructor: a task's own).
// Fields no parameter binds keep their default. Declared once, typically in a
// function-local static:
//
//   static const ConfigSchema<Config>& schema() {
//     static const ConfigSchema<Config> s = [] {
//       ConfigSchema<Config> s;
//       s.add("hidden", &Config::hidden, "units per hidden layer").range(1, 8192);
//       s.add("hidden_aux", [](Config& c) -> int& { return c.aux.hidden; }, "...");
//       s.add_choice("policy", &Config::policy, {{"cem", Policy::cem}, {"actor", Policy::actor}}, "...");
//       return s;
//     }();
//     return s;
//   }
//
// Field types: bool, integers (a value the type cannot hold is refused, never wrapped),
// float, double, std::string, Params (a free-form table) and enums through add_choice.
template <class Config>
class ConfigSchema {
 public:
  // Defaults from a default-constructed Config, or from `defaults` (a task's own).
  explicit ConfigSchema(Config defaults = Config{}) : defaults_(std::move(defaults)) {}

  // A parameter stored in `field` of Config; its default is the field's initial value.
  template <class Field>
  ParamSpec& add(std::string name, Field Config::*field, std::string doc) {
    return add(std::move(name), [field](Config& c) -> Field& { return c.*field; }, std::move(doc));
  }

  // A parameter stored where `at` points (a nested field: c.aux.hidden); `at` takes a
  // Config& and returns a reference to the field.
  template <class At>
    requires std::is_invocable_v<At, Config&>
  ParamSpec& add(std::string name, At at, std::string doc) {
    using Field = std::remove_reference_t<std::invoke_result_t<At, Config&>>;
    Config defaults = defaults_;
    const Field def = at(defaults);
    std::string key = name;
    ParamSpec* spec = nullptr;
    if constexpr (std::is_same_v<Field, bool>) {
      spec = &schema_.add_bool(std::move(name), def, std::move(doc));
      readers_.push_back([at, key](const Params& p, Config& c) { at(c) = p.get_bool(key); });
    } else if constexpr (std::is_integral_v<Field>) {
      spec = &schema_.add_int(std::move(name), static_cast<std::int64_t>(def), std::move(doc));
      readers_.push_back([at, key](const Params& p, Config& c) {
        const std::int64_t v = p.get_int(key);
        // a value the field cannot hold is refused, not wrapped (an unset range is the type's)
        if (!std::in_range<Field>(v))
          throw ParamError(key, "'" + key + "' = " + std::to_string(v) + " does not fit the setting's " +
                                    (std::is_signed_v<Field> ? "signed " : "unsigned ") +
                                    std::to_string(8 * sizeof(Field)) + "-bit integer");
        at(c) = static_cast<Field>(v);
      });
    } else if constexpr (std::is_same_v<Field, float>) {
      spec = &schema_.add_real(std::move(name), detail::shortest_double(def), std::move(doc));
      readers_.push_back([at, key](const Params& p, Config& c) { at(c) = static_cast<float>(p.get_real(key)); });
    } else if constexpr (std::is_same_v<Field, double>) {
      spec = &schema_.add_real(std::move(name), def, std::move(doc));
      readers_.push_back([at, key](const Params& p, Config& c) { at(c) = p.get_real(key); });
    } else if constexpr (std::is_same_v<Field, Params>) {
      spec = &schema_.add_table(std::move(name), std::move(doc));  // a free-form table: empty by default
      readers_.push_back([at, key](const Params& p, Config& c) { at(c) = p.get_table(key); });
    } else {
      static_assert(std::is_same_v<Field, std::string>, "a ConfigSchema field is bool, an integer, float, "
                                                        "double, std::string or Params (enums: add_choice)");
      spec = &schema_.add_string(std::move(name), def, std::move(doc));
      readers_.push_back([at, key](const Params& p, Config& c) { at(c) = p.get_string(key); });
    }
    return *spec;
  }

  // A string parameter naming one of an enum's values; the default is the name of the
  // field's initial value, and the names are the only values accepted.
  template <class Enum>
  ParamSpec& add_choice(std::string name, Enum Config::*field, ChoiceNames<Enum> names, std::string doc) {
    return add_choice(std::move(name), [field](Config& c) -> Enum& { return c.*field; }, std::move(names),
                      std::move(doc));
  }
  template <class At, class Enum = std::remove_reference_t<std::invoke_result_t<At, Config&>>>
    requires std::is_invocable_v<At, Config&>
  ParamSpec& add_choice(std::string name, At at, ChoiceNames<Enum> names, std::string doc) {
    Config defaults = defaults_;
    std::string def;
    std::vector<std::string> choices;
    for (const auto& [text, value] : names) {
      choices.push_back(text);
      if (value == at(defaults)) def = text;
    }
    std::string key = name;
    ParamSpec& spec = schema_.add_string(std::move(name), def, std::move(doc)).one_of(choices);
    readers_.push_back([at, key, names](const Params& p, Config& c) {
      const std::string& text = p.get_string(key);
      for (const auto& [n, value] : names)
        if (n == text) {
          at(c) = value;
          return;
        }
      throw ParamError(key, "'" + key + "' = \"" + text + "\" names no choice");  // apply_schema refused it already
    });
    return spec;
  }

  // Every parameter of a sub-schema, stored in the member `at` points to (the SDK's
  // action noise inside an explorer's Config).
  template <class Sub, class At>
    requires std::is_invocable_v<At, Config&>
  void include(const ConfigSchema<Sub>& sub, At at) {
    for (const auto& spec : sub.schema().specs()) schema_.add_spec(spec);
    readers_.push_back([sub, at](const Params& p, Config& c) { at(c) = sub.read(p); });
  }

  // A check across fields that a range cannot express (more elites than samples), run by
  // read() on the finished Config; it throws ParamError naming the key at fault.
  void check(std::function<void(const Config&)> rule) { checks_.push_back(std::move(rule)); }

  // A parameter the component reads itself (a table, say): declared here so it is
  // listed and validated, but no field is filled.
  ParamSchema& unbound() { return schema_; }

  const ParamSchema& schema() const { return schema_; }

  // The defaults with every bound field read from parameters validated against
  // schema(); throws ParamError where a check fails.
  Config read(const Params& p) const {
    Config c = defaults_;
    for (const auto& r : readers_) r(p, c);
    for (const auto& rule : checks_) rule(c);
    return c;
  }

 private:
  Config defaults_;
  ParamSchema schema_;
  std::vector<std::function<void(const Params&, Config&)>> readers_;
  std::vector<std::function<void(const Config&)>> checks_;
};

}  // namespace xplore
