// SPDX-License-Identifier: MIT
// Registers conformance cases for loaded components and runs GoogleTest over them.
#include "check.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "components.h"
#include "manifest.h"
#include "xplore/testing/conformance.h"

namespace fs = std::filesystem;

namespace xplore::kernel {
namespace {

Params defaults(const ComponentRef& ref) { return apply_schema(ref.entry->schema, Params{}); }

// The parameters a checked component gets: its defaults, with the command line's --set
// values (validated against its schema, so an unknown key or a bad value is refused).
Params checked_params(const ComponentRef& ref, const Section& overrides) {
  return validate(overrides, ref.entry->schema, "xplore check (" + ref.entry->id + ")");
}

LearnerContext learner_context(const EnvSpec& spec, std::uint64_t seed, const std::string& name) {
  return LearnerContext{spec, Rng(seed).derive(name), 1, name};
}

// The learner an explorer is checked with: the first (by id) that accepts the spec.
std::optional<ComponentRef> learner_for(const PluginLoader& loader, const EnvSpec& spec) {
  for (const auto& ref : loader.components(ComponentKind::learner)) {
    try {
      make_learner(ref, defaults(ref), learner_context(spec, 0, "learner"));
      return ref;
    } catch (const std::exception&) {
    }
  }
  return std::nullopt;
}

void add_learner_cases(const ComponentRef& ref, const Params& params, int& problems) {
  int accepted = 0;
  for (const auto& [spec_name, spec] : testing::standard_specs()) {
    try {
      make_learner(ref, params, learner_context(spec, 0, "learner"));
    } catch (const std::exception& e) {
      std::printf("note  %s does not take %s: %s\n", ref.entry->id.c_str(), spec_name.c_str(), e.what());
      continue;
    }
    ++accepted;
    testing::add_learner_case({ref.entry->id + " on " + spec_name, spec, [ref, params, spec](std::uint64_t seed) {
                                 return make_learner(ref, params, learner_context(spec, seed, "learner"));
                               }});
  }
  if (accepted == 0) {
    std::printf("FAIL  %s accepts none of the standard specs\n", ref.entry->id.c_str());
    ++problems;
  }
}

void add_explorer_cases(const ComponentRef& ref, const Params& params, const PluginLoader& loader, int& problems) {
  int accepted = 0;
  for (const auto& [spec_name, spec] : testing::standard_specs()) {
    auto learner_ref = learner_for(loader, spec);
    if (!learner_ref) {
      std::printf("note  no loaded learner takes %s; %s is not checked on it\n", spec_name.c_str(), ref.entry->id.c_str());
      continue;
    }
    const std::size_t batch_size = 16;
    auto make_rig = [ref, params, lref = *learner_ref, spec, batch_size](std::uint64_t seed) {
      testing::ExplorerRig rig;
      rig.learner = make_learner(lref, defaults(lref), learner_context(spec, seed, "learner"));
      ExplorerContext ctx;
      ctx.spec = spec;
      ctx.learner = rig.learner.get();
      ctx.rng = Rng(seed).derive("explorer");
      ctx.threads = 1;
      ctx.batch_size = batch_size;
      auto extra = std::make_shared<std::vector<std::shared_ptr<Learner>>>();
      ctx.make_learner = [lref, spec, seed, extra](const Params& overrides, const std::string& name) {
        Params p = defaults(lref);
        for (const auto& [k, e] : overrides.entries()) p.set(k, e.value, e.source);
        auto l = make_learner(lref, apply_schema(lref.entry->schema, p), learner_context(spec, seed, name));
        extra->push_back(l);
        return l;
      };
      auto explorer = make_explorer(ref, params, ctx);
      // the rig keeps the explorer's extra learners alive with it
      rig.explorer = std::shared_ptr<Explorer>(explorer.get(), [explorer, extra](Explorer*) {});
      return rig;
    };
    try {
      make_rig(0);
    } catch (const std::exception& e) {
      std::printf("note  %s does not take %s: %s\n", ref.entry->id.c_str(), spec_name.c_str(), e.what());
      continue;
    }
    ++accepted;
    testing::add_explorer_case(
        {ref.entry->id + " with " + learner_ref->entry->id + " on " + spec_name, spec, batch_size, make_rig});
  }
  if (accepted == 0) {
    std::printf("FAIL  %s could not be checked on any standard spec\n", ref.entry->id.c_str());
    ++problems;
  }
}

}  // namespace

int run_check(const std::string& target, PluginLoader& loader, const std::vector<std::string>& gtest_args,
              const Section& overrides) {
  std::vector<ComponentRef> chosen;
  const bool is_file = target.find('/') != std::string::npos && (fs::exists(target) || target.ends_with(".so"));
  if (is_file) {
    const fs::path canonical = fs::weakly_canonical(target);
    if (!loader.load_file(canonical)) {
      for (const auto& f : loader.failures())
        if (f.path == canonical) std::printf("FAIL  %s: %s\n", f.path.c_str(), f.reason.c_str());
      return 1;
    }
    for (auto kind : {ComponentKind::env, ComponentKind::learner, ComponentKind::explorer})
      for (const auto& ref : loader.components(kind))
        if (ref.plugin->path == canonical) chosen.push_back(ref);
    // a component of this file refused as a duplicate is a failure of the file
    for (const auto& f : loader.failures())
      if (f.path == canonical) std::printf("warn  %s\n", f.reason.c_str());
    if (chosen.empty()) {
      std::printf("FAIL  %s registers no component\n", target.c_str());
      return 1;
    }
  } else {
    bool found = false;
    for (auto kind : {ComponentKind::env, ComponentKind::learner, ComponentKind::explorer}) {
      try {
        chosen.push_back(loader.find(target, kind));
        found = true;
        break;
      } catch (const UnknownComponent&) {
      }
    }
    if (!found) {
      try {
        loader.find(target, ComponentKind::env);
      } catch (const UnknownComponent& e) {
        std::printf("FAIL  %s\n", e.what());
      }
      return 1;
    }
  }

  int problems = 0;
  for (const auto& ref : chosen) {
    std::printf("check %s %s (plugin %s %s)\n", component_kind_name(ref.entry->kind), ref.entry->id.c_str(),
                ref.plugin->name.c_str(), ref.plugin->version.c_str());
    Params params;
    try {
      params = checked_params(ref, overrides);
    } catch (const ManifestError& e) {
      std::printf("FAIL  %s\n", e.what());
      ++problems;
      continue;
    }
    for (const auto& [key, entry] : overrides.params.entries())
      std::printf("      with %s = %s\n", key.c_str(), format_param_value(params.entries().at(key).value).c_str());
    switch (ref.entry->kind) {
      case ComponentKind::env:
        testing::add_env_case({ref.entry->id, [ref, params] { return make_env(ref, params, EnvContext{"check"}); }});
        break;
      case ComponentKind::learner: add_learner_cases(ref, params, problems); break;
      case ComponentKind::explorer: add_explorer_cases(ref, params, loader, problems); break;
    }
  }
  std::printf("\n");
  std::fflush(stdout);

  std::vector<std::string> args = {"xplore-check"};
  args.insert(args.end(), gtest_args.begin(), gtest_args.end());
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  int argc = static_cast<int>(argv.size());
  ::testing::InitGoogleTest(&argc, argv.data());
  testing::use_report_printer();
  const int rc = RUN_ALL_TESTS();
  return rc == 0 && problems == 0 ? 0 : 1;
}

}  // namespace xplore::kernel
