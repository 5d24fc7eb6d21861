// SPDX-License-Identifier: MIT
// Factory calls with error mapping.
#include "components.h"

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <thread>

namespace xplore::kernel {

std::string describe(const ComponentRef& ref) {
  return "plugin '" + ref.plugin->name + "' (" + ref.plugin->path.string() + "), " +
         component_kind_name(ref.entry->kind) + " '" + ref.entry->id + "'";
}

namespace {

double factory_timeout_s = 120;

// Ends the process if not cancelled (destroyed) within the factory timeout.
class Watchdog {
 public:
  explicit Watchdog(std::string what) : what_(std::move(what)), thread_([this] { watch(); }) {}
  ~Watchdog() {
    {
      std::lock_guard<std::mutex> lock(m_);
      done_ = true;
    }
    cv_.notify_one();
    thread_.join();
  }

 private:
  void watch() {
    std::unique_lock<std::mutex> lock(m_);
    if (cv_.wait_for(lock, std::chrono::duration<double>(factory_timeout_s), [this] { return done_; })) return;
    std::fprintf(stderr, "error: %s: the factory did not return within %g s (run.factory_timeout_s); stopping\n",
                 what_.c_str(), factory_timeout_s);
    std::fflush(stderr);
    std::_Exit(1);
  }
  std::string what_;
  std::mutex m_;
  std::condition_variable cv_;
  bool done_ = false;
  std::thread thread_;
};

template <typename F>
auto call_factory(const ComponentRef& ref, const Params& params, F&& f) {
  try {
    auto made = [&] {
      Watchdog watchdog(describe(ref));
      return f();
    }();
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

void set_factory_timeout(double seconds) { factory_timeout_s = seconds; }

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
