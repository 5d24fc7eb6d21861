// SPDX-License-Identifier: MIT
// xplore._core: the kernel's env side for Python. Loads the plugins, makes any env
// plugin's env with parameters checked against its schema, and steps it writing the
// observation straight into a NumPy array the caller made (no copy per step). Every
// failure inside the plugin becomes a Python error naming the plugin, its file, the env
// and the step; xplore/env.py builds the gymnasium.Env on top.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/stl/vector.h>

#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "components.h"
#include "loader.h"
#include "manifest.h"
#include "xplore/env.h"
#include "xplore/version.h"

namespace nb = nanobind;
using namespace xplore;
using namespace xplore::kernel;

namespace {

using FloatArray = nb::ndarray<float, nb::c_contig, nb::device::cpu>;
using ConstFloatArray = nb::ndarray<const float, nb::c_contig, nb::device::cpu>;

// The one loader of the process: plugins load once, the first time an env is asked for.
PluginLoader& loader() {
  static PluginLoader instance;
  return instance;
}
bool loaded = false;

// Loads every plugin in `folders`, then XPLORE_PLUGIN_PATH's, the first time; returns
// "path: reason" for each library that did not load then. Later calls load nothing and
// return nothing, so each failure is reported once.
std::vector<std::string> load_plugins(const std::vector<std::string>& folders, bool allow_writable) {
  if (loaded) return {};
  loaded = true;
  loader().set_allow_writable(allow_writable);
  std::vector<std::filesystem::path> paths(folders.begin(), folders.end());
  for (auto& p : PluginLoader::default_search_path()) paths.push_back(p);  // XPLORE_PLUGIN_PATH
  loader().load_folders(paths);
  std::vector<std::string> failures;
  for (const auto& f : loader().failures()) failures.push_back(f.path.string() + ": " + f.reason);
  return failures;
}

std::vector<std::string> env_ids() { return loader().ids(ComponentKind::env); }

// A space as plain values: ("box", low, high, 0) or ("discrete", [], [], n).
using SpaceTuple = std::tuple<std::string, std::vector<float>, std::vector<float>, std::int64_t>;
SpaceTuple space_tuple(const Space& s) {
  if (s.is_discrete()) return {"discrete", {}, {}, s.n()};
  return {"box", s.low(), s.high(), 0};
}

class NativeEnv {
 public:
  // `sets` are "key=value" with the value in TOML syntax, as `xplore check --set` takes.
  NativeEnv(const std::string& id, const std::vector<std::string>& sets, const std::string& instance) {
    ref_ = loader().find(id, ComponentKind::env);
    const Section section = parameter_overrides(sets, "xplore.make");
    const Params params = validate(section, ref_.entry->schema, "xplore.make(\"" + id + "\")");
    env_ = make_env(ref_, params, EnvContext{instance});
    who_ = describe(ref_);
    spec_ = env_->spec();
    if (const std::string bad = spec_.observation.validate(); !bad.empty())
      throw ComponentError(who_ + ": observation space: " + bad);
    if (const std::string bad = spec_.action.validate(); !bad.empty())
      throw ComponentError(who_ + ": action space: " + bad);
    action_.resize(spec_.action.dim());
  }

  SpaceTuple observation_space() const { return space_tuple(spec_.observation); }
  SpaceTuple action_space() const { return space_tuple(spec_.action); }
  std::vector<std::size_t> observation_shape() const {
    if (!spec_.observation_shape.empty()) return spec_.observation_shape;
    return {spec_.observation.dim()};
  }
  int max_episode_steps() const { return spec_.max_episode_steps; }
  bool seed_sensitive() const { return spec_.seed_sensitive; }
  // (goal_dim, achieved_offset, desired_offset) for goal environments
  std::optional<std::tuple<std::size_t, std::size_t, std::size_t>> goal() const {
    if (!spec_.goal) return std::nullopt;
    return std::make_tuple(spec_.goal->goal_dim, spec_.goal->achieved_offset, spec_.goal->desired_offset);
  }
  const std::string& who() const { return who_; }
  std::int64_t steps() const { return step_; }
  const std::vector<std::string>& episode_measures() const { return spec_.episode_measures; }

  // The env's measures of the episode so far, one per name of episode_measures.
  std::vector<double> measure_episode() const {
    std::vector<double> out(spec_.episode_measures.size(), std::nan(""));
    if (!out.empty()) call("measure_episode after step " + std::to_string(step_), [&] { env_->measure_episode(out); });
    return out;
  }

  void reset(std::optional<std::uint64_t> seed, FloatArray obs) {
    check_size(obs.size(), spec_.observation.dim(), "reset: the observation array");
    call("reset", [&] { env_->reset(seed, std::span<float>(obs.data(), obs.size())); });
    step_ = 0;
  }

  // Returns (reward, terminated, truncated, is_success); is_success is NaN where the
  // task has no notion of success.
  std::tuple<float, bool, bool, float> step(ConstFloatArray action, FloatArray obs) {
    check_size(action.size(), spec_.action.dim(), "step: the action");
    check_size(obs.size(), spec_.observation.dim(), "step: the observation array");
    for (std::size_t i = 0; i < action_.size(); ++i) {
      action_[i] = action.data()[i];
      if (!std::isfinite(action_[i]))
        throw nb::value_error((who_ + ": step " + std::to_string(step_ + 1) + ": action[" + std::to_string(i) +
                               "] is not finite (" + std::to_string(action_[i]) + ")").c_str());
    }
    StepResult r;
    call("step " + std::to_string(step_ + 1), [&] { r = env_->step(action_, std::span<float>(obs.data(), obs.size())); });
    ++step_;
    return {r.reward, r.terminated, r.truncated, r.is_success};
  }

  // (width, height, rgb bytes) of the current state, or None where the env does not draw.
  std::optional<std::tuple<int, int, nb::bytes>> render(int width, int height) {
    Frame frame;
    bool drawn = false;
    call("render after step " + std::to_string(step_), [&] { drawn = env_->render(width, height, frame); });
    if (!drawn) return std::nullopt;
    return std::make_tuple(frame.width, frame.height,
                           nb::bytes(reinterpret_cast<const char*>(frame.rgb.data()), frame.rgb.size()));
  }

  float compute_reward(ConstFloatArray achieved, ConstFloatArray desired) const {
    float r = 0;
    call("compute_reward", [&] {
      r = env_->compute_reward(std::span<const float>(achieved.data(), achieved.size()),
                               std::span<const float>(desired.data(), desired.size()));
    });
    return r;
  }

 private:
  void check_size(std::size_t got, std::size_t want, const char* what) const {
    if (got != want)
      throw nb::value_error((who_ + ": " + what + " has " + std::to_string(got) + " values, expected " +
                             std::to_string(want)).c_str());
  }

  // Runs a call into the plugin without the GIL; its exceptions name the plugin, the env,
  // and the call with its step ("step 12").
  template <typename F>
  void call(const std::string& what, F&& f) const {
    std::string error;
    {
      nb::gil_scoped_release release;
      try {
        f();
      } catch (const std::exception& e) {
        error = e.what();
      } catch (...) {
        error = "a non-standard exception";
      }
    }
    if (!error.empty())
      throw std::runtime_error(who_ + ": " + what + ": " + error);
  }

  ComponentRef ref_;
  std::shared_ptr<Env> env_;
  std::string who_;
  EnvSpec spec_;
  std::vector<float> action_;
  std::int64_t step_ = 0;
};

}  // namespace

NB_MODULE(_core, m) {
  m.doc() = "Xplore's kernel, the env side: plugins, envs and their spaces";
  m.attr("sdk_version") = kSdkVersion;
  m.attr("plugin_install_dir") = XPLORE_PLUGIN_INSTALL_DIR;  // below the package, as below a prefix

  // a bad parameter or an unknown id is the caller's mistake: ValueError
  nb::register_exception_translator([](const std::exception_ptr& p, void*) {
    try {
      std::rethrow_exception(p);
    } catch (const ManifestError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const UnknownComponent& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });

  m.def("load_plugins", &load_plugins, nb::arg("folders"), nb::arg("allow_writable") = false,
        "Loads the plugins of these folders and of XPLORE_PLUGIN_PATH once; returns the failures.");
  m.def("env_ids", &env_ids, "Every env id the loaded plugins register.");

  nb::class_<NativeEnv>(m, "NativeEnv")
      .def(nb::init<const std::string&, const std::vector<std::string>&, const std::string&>(), nb::arg("id"),
           nb::arg("sets") = std::vector<std::string>{}, nb::arg("instance") = "python")
      .def_prop_ro("observation_space", &NativeEnv::observation_space)
      .def_prop_ro("action_space", &NativeEnv::action_space)
      .def_prop_ro("observation_shape", &NativeEnv::observation_shape)
      .def_prop_ro("max_episode_steps", &NativeEnv::max_episode_steps)
      .def_prop_ro("seed_sensitive", &NativeEnv::seed_sensitive)
      .def_prop_ro("goal", &NativeEnv::goal)
      .def_prop_ro("who", &NativeEnv::who)
      .def_prop_ro("steps", &NativeEnv::steps)
      .def_prop_ro("episode_measures", &NativeEnv::episode_measures)
      .def("measure_episode", &NativeEnv::measure_episode)
      .def("reset", &NativeEnv::reset, nb::arg("seed").none(), nb::arg("obs"))
      .def("step", &NativeEnv::step, nb::arg("action"), nb::arg("obs"))
      .def("render", &NativeEnv::render, nb::arg("width"), nb::arg("height"))
      .def("compute_reward", &NativeEnv::compute_reward, nb::arg("achieved"), nb::arg("desired"));
}
