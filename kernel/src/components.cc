// Factory calls with error mapping.
#include "components.h"

namespace xplore::kernel {

std::string describe(const ComponentRef& ref) {
  return "plugin '" + ref.plugin->name + "' (" + ref.plugin->path.string() + "), " +
         component_kind_name(ref.entry->kind) + " '" + ref.entry->id + "'";
}

namespace {

template <typename F>
auto call_factory(const ComponentRef& ref, const Params& params, F&& f) {
  try {
    auto made = f();
    if (!made) throw ComponentError(describe(ref) + ": factory returned nothing");
    return hold_library(std::move(made), ref.plugin);
  } catch (const ParamError& e) {
    std::string where;
    if (params.has(e.key())) where = params.source(e.key()).describe() + ": ";
    else if (!params.origin.file.empty()) where = params.origin.describe() + ": ";
    throw ManifestError(where + "'" + e.key() + "' rejected by " + ref.entry->id + ": " + e.what());
  } catch (const ComponentError&) {
    throw;
  } catch (const ManifestError&) {
    throw;
  } catch (const std::exception& e) {
    throw ComponentError(describe(ref) + " failed to construct: " + e.what());
  } catch (...) {
    throw ComponentError(describe(ref) + " failed to construct (unknown exception)");
  }
}

}  // namespace

std::shared_ptr<Env> make_env(const ComponentRef& ref, const Params& params, const EnvContext& ctx) {
  return call_factory(ref, params, [&] { return ref.entry->make_env(params, ctx); });
}

std::shared_ptr<Learner> make_learner(const ComponentRef& ref, const Params& params, const LearnerContext& ctx) {
  return call_factory(ref, params, [&] { return ref.entry->make_learner(params, ctx); });
}

std::shared_ptr<Explorer> make_explorer(const ComponentRef& ref, const Params& params, const ExplorerContext& ctx) {
  return call_factory(ref, params, [&] { return ref.entry->make_explorer(params, ctx); });
}

}  // namespace xplore::kernel
