// SPDX-License-Identifier: MIT
// gymnasium/Env-v0: any Gymnasium env as an Xplore env, named by its Gymnasium id or an
// entry point. This library has no Python in it, so it loads anywhere; making an env loads
// the host library (host.cc, beside it in gymnasium/) that holds the Python. The host is
// built without libpython: inside a Python process (xplore.make) its Python symbols are
// the process's own; elsewhere (the xplore command line) this plugin first loads
// libpython with RTLD_GLOBAL so they resolve there. A process never holds two Pythons.
#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>

#include "host.h"
#include "xplore/plugin.h"

namespace {

using namespace xplore;
using xplore::gymnasium_host::Config;
using xplore::gymnasium_host::comma_list;
using xplore::gymnasium_host::MakeFunction;

ParamSchema schema() {
  ParamSchema s;
  s.add_string("gymnasium_id", "", "the Gymnasium id to make (gymnasium.make), e.g. \"Pendulum-v1\"");
  s.add_string("entry_point", "", "or a callable that makes the env, \"module:Class\" or \"module:function\"");
  s.add_table("kwargs", "keyword arguments for gymnasium.make or the entry point");
  s.add_string("imports", "", "modules to import first (comma separated), e.g. ones that register ids");
  s.add_int("max_episode_steps", 0, "truncate after this many steps; 0: the limit Gymnasium registered").at_least(0);
  s.add_bool("flatten", false, "flatten a Dict or Tuple observation (gymnasium.wrappers.FlattenObservation)");
  s.add_string("measures", "",
               "info keys (comma separated) whose latest numbers are the episode measures, e.g. \"x_position\"");
  s.add_string("python", "",
               "the python whose environment an embedded interpreter uses (default: XPLORE_PYTHON, then "
               "VIRTUAL_ENV's, then the build's)");
  return s;
}

// The folder this library was loaded from.
std::filesystem::path own_folder() {
  Dl_info info{};
  dladdr(reinterpret_cast<void*>(&schema), &info);
  return std::filesystem::path(info.dli_fname ? info.dli_fname : ".").parent_path();
}

std::string default_python() {
  if (const char* p = std::getenv("XPLORE_PYTHON"); p && *p) return p;
  if (const char* v = std::getenv("VIRTUAL_ENV"); v && *v) return std::string(v) + "/bin/python";
  if (std::filesystem::exists(XPLORE_GYMNASIUM_PYTHON)) return XPLORE_GYMNASIUM_PYTHON;
  return "python3";
}

// Loads libpython (where the process has no Python) and the host; throws with dlerror's text.
MakeFunction host() {
  static std::once_flag once;
  static MakeFunction make = nullptr;
  static std::string error;
  std::call_once(once, [] {
    if (!dlsym(RTLD_DEFAULT, "Py_IsInitialized") && !dlopen(XPLORE_LIBPYTHON, RTLD_NOW | RTLD_GLOBAL)) {
      error = std::string("could not load ") + XPLORE_LIBPYTHON + " (Debian's libpython3-dev): " + dlerror();
      return;
    }
    const auto file = own_folder() / "gymnasium" / "xplore_gymnasium_host.so";
    void* library = dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!library) {
      error = "could not load the host library " + file.string() + ": " + dlerror();
      return;
    }
    make = reinterpret_cast<MakeFunction>(dlsym(library, "xplore_gymnasium_host_make"));
    if (!make) error = file.string() + " has no xplore_gymnasium_host_make";
  });
  if (!make) throw std::runtime_error(error);
  return make;
}

std::unique_ptr<Env> make_env(const Params& p) {
  Config c;
  c.id = p.get_string("gymnasium_id");
  c.entry_point = p.get_string("entry_point");
  if (c.id.empty() == c.entry_point.empty())
    throw ParamError(c.id.empty() ? "gymnasium_id" : "entry_point",
                     "set exactly one of gymnasium_id (a Gymnasium id) and entry_point (\"module:Class\")");
  if (!c.entry_point.empty() && c.entry_point.find(':') == std::string::npos)
    throw ParamError("entry_point", "expected \"module:Class\" or \"module:function\", got \"" + c.entry_point + "\"");
  c.kwargs = &p.get_table("kwargs");
  c.imports = p.get_string("imports");
  c.max_episode_steps = static_cast<int>(p.get_int("max_episode_steps"));
  c.flatten = p.get_bool("flatten");
  c.measures = comma_list(p.get_string("measures"));
  if (const std::string why = check_measure_names(c.measures); !why.empty()) throw ParamError("measures", why);
  c.python = p.get_string("python").empty() ? default_python() : p.get_string("python");
  c.name = "gymnasium/Env-v0 (" + (c.id.empty() ? c.entry_point : c.id) + ")";
  std::string error;
  Env* env = host()(c, error);
  if (!env) throw std::runtime_error(error);
  return std::unique_ptr<Env>(env);
}

}  // namespace

XPLORE_PLUGIN("gymnasium", "1.0.0", registry) {
  registry.add_env("gymnasium/Env-v0", "Any Gymnasium env (an id or an entry point), hosted in Python", schema(),
                   [](const Params& p, const EnvContext&) { return make_env(p); });
}
