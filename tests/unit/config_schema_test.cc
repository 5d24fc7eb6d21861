// SPDX-License-Identifier: MIT
// The SDK's ConfigSchema: a parameter declared once gives the schema's default (the
// field's initialiser), type, range and doc, and the reading into the Config; values a
// field cannot hold, cross-field rules and included sub-schemas behave as documented.
#include "xplore/config_schema.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <string>

namespace xplore {
namespace {

enum class Shape { round, square };

struct Inner {
  int width = 7;
  double rate = 0.5;
};

struct Sub {
  double low = 0.1;
  double high = 0.9;
};

struct Config {
  int hidden = 64;
  float lr = 1e-3f;
  double gamma = 0.99;
  bool flag = true;
  std::uint64_t steps = 250000;
  std::string name = "alpha";
  Shape shape = Shape::square;
  Inner inner;
  Sub sub;
  Params table;
  int unbound = 42;  // no parameter: keeps its default
};

ConfigSchema<Sub> sub_schema() {
  ConfigSchema<Sub> s;
  s.add("low", &Sub::low, "lower bound").range(0.0, 1.0);
  s.add("high", &Sub::high, "upper bound").range(0.0, 1.0);
  s.check([](const Sub& c) {
    if (c.low > c.high) throw ParamError("low", "low must not exceed high");
  });
  return s;
}

const ConfigSchema<Config>& schema() {
  static const ConfigSchema<Config> s = [] {
    ConfigSchema<Config> s;
    s.add("hidden", &Config::hidden, "units").range(1, 8192);
    s.add("lr", &Config::lr, "learning rate");
    s.add("gamma", &Config::gamma, "discount").range(0.0, 1.0);
    s.add("flag", &Config::flag, "a switch");
    s.add("steps", &Config::steps, "a count").at_least(0);
    s.add("name", &Config::name, "a name");
    s.add_choice("shape", &Config::shape, {{"round", Shape::round}, {"square", Shape::square}}, "a choice");
    s.add("width", [](Config& c) -> int& { return c.inner.width; }, "nested");
    s.add("table", &Config::table, "free-form");
    s.include(sub_schema(), [](Config& c) -> Sub& { return c.sub; });
    s.check([](const Config& c) {
      if (c.hidden % 2 != 0) throw ParamError("hidden", "hidden must be even");
    });
    return s;
  }();
  return s;
}

Params given(std::initializer_list<std::pair<const char*, ParamValue>> values) {
  Params p;
  for (const auto& [k, v] : values) p.set(k, v);
  return p;
}

std::string error_key(const Params& p) {
  try {
    schema().read(apply_schema(schema().schema(), p));
  } catch (const ParamError& e) {
    return e.key();
  }
  return "";
}

TEST(ConfigSchema, DefaultsAreTheFieldInitialisersInDeclarationOrder) {
  const auto& specs = schema().schema().specs();
  std::vector<std::string> names;
  for (const auto& s : specs) names.push_back(s.name);
  EXPECT_EQ(names, (std::vector<std::string>{"hidden", "lr", "gamma", "flag", "steps", "name", "shape", "width",
                                             "table", "low", "high"}));
  const ParamSchema& s = schema().schema();
  EXPECT_EQ(std::get<std::int64_t>(s.find("hidden")->default_value), 64);
  EXPECT_EQ(s.find("hidden")->type, ParamType::integer);
  EXPECT_EQ(*s.find("hidden")->max, 8192.0);
  // a float default is listed as written, not as its widened binary value
  EXPECT_EQ(std::get<double>(s.find("lr")->default_value), 0.001);
  EXPECT_EQ(format_param_value(s.find("lr")->default_value), "0.001");
  EXPECT_EQ(std::get<bool>(s.find("flag")->default_value), true);
  EXPECT_EQ(std::get<std::int64_t>(s.find("steps")->default_value), 250000);
  EXPECT_EQ(std::get<std::string>(s.find("name")->default_value), "alpha");
  EXPECT_EQ(std::get<std::string>(s.find("shape")->default_value), "square");
  EXPECT_EQ(s.find("shape")->choices, (std::vector<std::string>{"round", "square"}));
  EXPECT_EQ(std::get<std::int64_t>(s.find("width")->default_value), 7);
  EXPECT_EQ(s.find("table")->type, ParamType::table);
  EXPECT_EQ(std::get<double>(s.find("low")->default_value), 0.1);
  EXPECT_EQ(s.find("hidden")->doc, "units");
}

TEST(ConfigSchema, ReadingTheDefaultsGivesTheDefaultConfig) {
  const Config c = schema().read(apply_schema(schema().schema(), Params{}));
  const Config d;
  EXPECT_EQ(c.hidden, d.hidden);
  EXPECT_EQ(c.lr, d.lr);  // the same float, bit for bit
  EXPECT_EQ(c.gamma, d.gamma);
  EXPECT_EQ(c.flag, d.flag);
  EXPECT_EQ(c.steps, d.steps);
  EXPECT_EQ(c.name, d.name);
  EXPECT_EQ(c.shape, d.shape);
  EXPECT_EQ(c.inner.width, d.inner.width);
  EXPECT_EQ(c.sub.low, d.sub.low);
  EXPECT_TRUE(c.table.entries().empty());
  EXPECT_EQ(c.unbound, 42);
}

TEST(ConfigSchema, ReadsEveryBoundFieldAndLeavesTheRest) {
  auto table = std::make_shared<Params>();
  table->set("lr", 1e-4);
  const Config c = schema().read(apply_schema(
      schema().schema(),
      given({{"hidden", std::int64_t{128}}, {"lr", 0.25}, {"gamma", std::int64_t{1}}, {"flag", false},
             {"steps", std::int64_t{9}}, {"name", std::string("beta")}, {"shape", std::string("round")},
             {"width", std::int64_t{3}}, {"table", std::shared_ptr<const Params>(table)}, {"high", 0.95}})));
  EXPECT_EQ(c.hidden, 128);
  EXPECT_EQ(c.lr, 0.25f);
  EXPECT_EQ(c.gamma, 1.0);  // an integer where a float is declared
  EXPECT_FALSE(c.flag);
  EXPECT_EQ(c.steps, 9u);
  EXPECT_EQ(c.name, "beta");
  EXPECT_EQ(c.shape, Shape::round);
  EXPECT_EQ(c.inner.width, 3);
  EXPECT_EQ(c.inner.rate, 0.5);  // a nested field no parameter binds
  EXPECT_EQ(c.table.get_real("lr"), 1e-4);
  EXPECT_EQ(c.sub.high, 0.95);
  EXPECT_EQ(c.sub.low, 0.1);
  EXPECT_EQ(c.unbound, 42);
}

TEST(ConfigSchema, AValueTheFieldCannotHoldIsRefusedNotWrapped) {
  // "width" has no declared range: 2^40 does not fit its int
  EXPECT_EQ(error_key(given({{"width", std::int64_t{1} << 40}})), "width");
  // nor does a negative count fit an unsigned field
  struct Counts {
    std::uint32_t n = 1;
  };
  ConfigSchema<Counts> counts;
  counts.add("n", &Counts::n, "a count");
  EXPECT_THROW(counts.read(apply_schema(counts.schema(), given({{"n", std::int64_t{-1}}}))), ParamError);
  EXPECT_THROW(counts.read(apply_schema(counts.schema(), given({{"n", std::int64_t{1} << 33}}))), ParamError);
  EXPECT_EQ(counts.read(apply_schema(counts.schema(), given({{"n", std::int64_t{4000000000}}}))).n, 4000000000u);
}

TEST(ConfigSchema, RangesChoicesAndChecksNameTheKey) {
  EXPECT_EQ(error_key(given({{"hidden", std::int64_t{0}}})), "hidden");           // below the range
  EXPECT_EQ(error_key(given({{"shape", std::string("oval")}})), "shape");         // not a choice
  EXPECT_EQ(error_key(given({{"hidden", std::int64_t{65}}})), "hidden");          // the check: odd
  EXPECT_EQ(error_key(given({{"low", 0.95}})), "low");                            // the sub-schema's check
  EXPECT_EQ(error_key(given({{"flag", std::int64_t{1}}})), "flag");               // the wrong type
  EXPECT_EQ(error_key(given({{"hidden", std::int64_t{66}}, {"low", 0.5}})), "");  // all fine
}

TEST(ConfigSchema, TaskDefaultsComeFromTheGivenObject) {
  Config task;
  task.hidden = 256;
  task.shape = Shape::round;
  ConfigSchema<Config> s(task);
  s.add("hidden", &Config::hidden, "units");
  s.add_choice("shape", &Config::shape, {{"round", Shape::round}, {"square", Shape::square}}, "a choice");
  EXPECT_EQ(std::get<std::int64_t>(s.schema().find("hidden")->default_value), 256);
  EXPECT_EQ(std::get<std::string>(s.schema().find("shape")->default_value), "round");
  EXPECT_EQ(s.read(apply_schema(s.schema(), Params{})).hidden, 256);
}

TEST(ConfigSchema, ANameDeclaredTwiceIsRefused) {
  ConfigSchema<Config> s;
  s.add("hidden", &Config::hidden, "units");
  EXPECT_THROW(s.add("hidden", &Config::hidden, "again"), std::invalid_argument);
  s.include(sub_schema(), [](Config& c) -> Sub& { return c.sub; });
  EXPECT_THROW(s.include(sub_schema(), [](Config& c) -> Sub& { return c.sub; }), std::invalid_argument);
}

}  // namespace
}  // namespace xplore
