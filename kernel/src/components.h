// SPDX-License-Identifier: MIT
// Making components through their plugin's factory: parameters validated, the library
// held alive by every object, and plugin exceptions turned into errors that name them.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>

#include "loader.h"
#include "manifest.h"
#include "xplore/plugin.h"

namespace xplore::kernel {

// A failure inside a plugin, with the plugin, component and what it was doing.
class ComponentError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Wraps an object made by a plugin so that it keeps the plugin loaded: the object is
// destroyed first, then the library reference is released.
template <typename T>
std::shared_ptr<T> hold_library(std::unique_ptr<T> object, std::shared_ptr<const LoadedPlugin> plugin) {
  struct Holder {
    std::shared_ptr<const LoadedPlugin> plugin;
    std::unique_ptr<T> object;
  };
  auto h = std::make_shared<Holder>(Holder{std::move(plugin), std::move(object)});
  T* raw = h->object.get();
  return std::shared_ptr<T>(h, raw);
}

// "plugin 'classic' (/path/xplore_classic.so), env 'classic/Pendulum-v1'"
std::string describe(const ComponentRef& ref);

// Factories that have not returned after this many seconds stop the kernel with an error
// naming the component (a plugin that hangs cannot be interrupted safely; nothing has been
// written when factories run). Set from [run] factory_timeout_s.
void set_factory_timeout(double seconds);

// Calls a factory; a ParamError becomes a ManifestError at the key's manifest location,
// any other exception a ComponentError naming plugin and component.
std::shared_ptr<Env> make_env(const ComponentRef& ref, const Params& params, const EnvContext& ctx);
std::shared_ptr<Learner> make_learner(const ComponentRef& ref, const Params& params, const LearnerContext& ctx);
std::shared_ptr<Explorer> make_explorer(const ComponentRef& ref, const Params& params, const ExplorerContext& ctx);

}  // namespace xplore::kernel
