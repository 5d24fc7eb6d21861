// SPDX-License-Identifier: MIT
// The plugin descriptor every Xplore .so exports, and the macro that defines it.
//
//   XPLORE_PLUGIN("classic", "1.0.0", registry) {
//     registry.add_env("classic/Pendulum-v1", "Swing a pendulum upright", schema, factory);
//   }
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "xplore/env.h"
#include "xplore/explorer.h"
#include "xplore/learner.h"
#include "xplore/params.h"
#include "xplore/version.h"

namespace xplore {

enum class ComponentKind { env, learner, explorer };
const char* component_kind_name(ComponentKind k);

using EnvFactory = std::function<std::unique_ptr<Env>(const Params&, const EnvContext&)>;
using LearnerFactory = std::function<std::unique_ptr<Learner>(const Params&, const LearnerContext&)>;
using ExplorerFactory = std::function<std::unique_ptr<Explorer>(const Params&, const ExplorerContext&)>;

// One component a plugin offers. Exactly one factory is set, matching `kind`.
struct ComponentEntry {
  ComponentKind kind = ComponentKind::env;
  std::string id;       // "namespace/Name-vN" or "name-vN"
  std::string summary;  // one line for `xplore plugins`
  ParamSchema schema;
  EnvFactory make_env;
  LearnerFactory make_learner;
  ExplorerFactory make_explorer;
};

// The components of one plugin, built by its registration function.
class ComponentRegistry {
 public:
  void add_env(std::string id, std::string summary, ParamSchema schema, EnvFactory f);
  void add_learner(std::string id, std::string summary, ParamSchema schema, LearnerFactory f);
  void add_explorer(std::string id, std::string summary, ParamSchema schema, ExplorerFactory f);
  const std::vector<ComponentEntry>& entries() const { return entries_; }

 private:
  std::vector<ComponentEntry> entries_;
};

// The plain-data head the kernel reads before touching any C++ object of the plugin.
// Its layout is fixed for ever at this version of the ABI; fields are only ever appended.
struct PluginDescriptor {
  std::uint32_t abi_version;
  std::uint32_t descriptor_size;  // sizeof(PluginDescriptor) as the plugin saw it
  const char* sdk_version;        // "major.minor.patch" of the SDK the plugin was built on
  const char* toolchain;          // kToolchainTag at the plugin's build
  const char* compiler;           // kCompilerFamily, for messages only
  const char* plugin_name;
  const char* plugin_version;
  // Called only after the handshake passed. Builds (once) and returns the components.
  const ComponentRegistry* (*components)();
};

// The entry point's symbol name: extern "C" const PluginDescriptor* xplore_plugin_descriptor().
inline constexpr const char* kEntryPointSymbol = "xplore_plugin_descriptor";

}  // namespace xplore

#define XPLORE_EXPORT __attribute__((visibility("default")))

// Defines the descriptor and the entry point; the braces that follow are the body of the
// registration function, with `registry_var` naming the ComponentRegistry to fill.
#define XPLORE_PLUGIN(plugin_name_str, plugin_version_str, registry_var)                   \
  static void xplore_register_components_(::xplore::ComponentRegistry& registry_var);      \
  static const ::xplore::ComponentRegistry* xplore_components_() {                         \
    static const ::xplore::ComponentRegistry registry = [] {                               \
      ::xplore::ComponentRegistry r;                                                       \
      xplore_register_components_(r);                                                      \
      return r;                                                                            \
    }();                                                                                   \
    return &registry;                                                                      \
  }                                                                                        \
  extern "C" XPLORE_EXPORT const ::xplore::PluginDescriptor* xplore_plugin_descriptor() {  \
    static const ::xplore::PluginDescriptor d{                                             \
        ::xplore::kAbiVersion,     sizeof(::xplore::PluginDescriptor),                     \
        ::xplore::kSdkVersion,     ::xplore::kToolchainTag,                                \
        ::xplore::kCompilerFamily, plugin_name_str,                                        \
        plugin_version_str,        &xplore_components_};                                   \
    return &d;                                                                             \
  }                                                                                        \
  static void xplore_register_components_(::xplore::ComponentRegistry& registry_var)
