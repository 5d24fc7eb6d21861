// SPDX-License-Identifier: MIT
// The gymnasium plugin's host library: a Gymnasium env, made by gymnasium.make or by an
// entry point, behind Xplore's Env. Every call into Python holds the GIL (taken with
// PyGILState_Ensure, so any thread of the kernel may step it), and a Python exception
// becomes a C++ one carrying the exception's type, message and the last frames of its
// traceback. In a process that is not Python (the xplore command line) the first env
// starts an interpreter on the configured Python's environment, and it lives until exit.
#define PY_SSIZE_T_CLEAN
#include <Python.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "host.h"

namespace xplore::gymnasium_host {
namespace {

// An owned reference; null-safe.
class Ref {
 public:
  Ref() = default;
  explicit Ref(PyObject* p) : p_(p) {}
  Ref(const Ref&) = delete;
  Ref& operator=(const Ref&) = delete;
  Ref(Ref&& o) noexcept : p_(o.p_) { o.p_ = nullptr; }
  Ref& operator=(Ref&& o) noexcept {
    std::swap(p_, o.p_);
    return *this;
  }
  ~Ref() { Py_XDECREF(p_); }
  PyObject* get() const { return p_; }
  explicit operator bool() const { return p_ != nullptr; }

 private:
  PyObject* p_ = nullptr;
};

class Gil {
 public:
  Gil() : state_(PyGILState_Ensure()) {}
  ~Gil() { PyGILState_Release(state_); }

 private:
  PyGILState_STATE state_;
};

// The pending Python exception as text ("ValueError: bad action" and the traceback's
// last lines), cleared.
std::string python_error() {
  PyObject *type = nullptr, *value = nullptr, *trace = nullptr;
  PyErr_Fetch(&type, &value, &trace);
  PyErr_NormalizeException(&type, &value, &trace);
  Ref t(type), v(value), tb(trace);
  std::string text = "a Python error";
  Ref module(PyImport_ImportModule("traceback"));
  if (module && v) {
    Ref lines(PyObject_CallMethod(module.get(), "format_exception", "OOO", t.get() ? t.get() : Py_None, v.get(),
                                  tb.get() ? tb.get() : Py_None));
    if (lines && PyList_Check(lines.get())) {
      const Py_ssize_t n = PyList_Size(lines.get());
      text.clear();
      // the last frames and the exception line: enough to find it, short enough to read
      for (Py_ssize_t i = std::max<Py_ssize_t>(0, n - 4); i < n; ++i)
        if (const char* s = PyUnicode_AsUTF8(PyList_GetItem(lines.get(), i))) text += s;
      while (!text.empty() && text.back() == '\n') text.pop_back();
    }
  }
  PyErr_Clear();
  return text;
}

// Throws with the pending Python error when `p` is null; else returns it owned.
Ref check(PyObject* p, const std::string& what) {
  if (!p) throw std::runtime_error(what + ": " + python_error());
  return Ref(p);
}

// Starts an interpreter where the process has none: on the environment of `python`
// (a virtual environment's bin/python finds its site-packages through pyvenv.cfg).
void ensure_interpreter(const std::string& python) {
  static std::once_flag once;
  std::call_once(once, [&] {
    if (Py_IsInitialized()) return;
    PyConfig config;
    PyConfig_InitPythonConfig(&config);
    config.install_signal_handlers = 0;  // Ctrl-C stays the kernel's
    PyStatus status = PyConfig_SetBytesString(&config, &config.program_name, python.c_str());
    if (!PyStatus_Exception(status)) status = Py_InitializeFromConfig(&config);
    PyConfig_Clear(&config);
    if (PyStatus_Exception(status))
      throw std::runtime_error(std::string("could not start Python (") + python + "): " +
                               (status.err_msg ? status.err_msg : "unknown error"));
    PyEval_SaveThread();  // the GIL is taken per call from here on
  });
}

// A Python value for an Xplore parameter value.
Ref to_python(const ParamValue& v);

Ref to_dict(const Params& p) {
  Ref d = check(PyDict_New(), "kwargs");
  for (const auto& [key, entry] : p.entries()) {
    Ref value = to_python(entry.value);
    if (PyDict_SetItemString(d.get(), key.c_str(), value.get()) != 0) check(nullptr, "kwargs " + key);
  }
  return d;
}

Ref to_python(const ParamValue& v) {
  if (const auto* b = std::get_if<bool>(&v)) return Ref(PyBool_FromLong(*b));
  if (const auto* i = std::get_if<std::int64_t>(&v)) return check(PyLong_FromLongLong(*i), "an integer");
  if (const auto* r = std::get_if<double>(&v)) return check(PyFloat_FromDouble(*r), "a float");
  if (const auto* s = std::get_if<std::string>(&v)) return check(PyUnicode_FromString(s->c_str()), "a string");
  return to_dict(*std::get<std::shared_ptr<const Params>>(v));
}

// The floats of any array-like (np.asarray(x, float32).ravel(), which is contiguous).
std::vector<float> floats_of(PyObject* numpy, PyObject* x, const std::string& what) {
  Ref array = check(PyObject_CallMethod(numpy, "asarray", "Os", x, "float32"), what);
  Ref flat = check(PyObject_CallMethod(array.get(), "ravel", nullptr), what);
  Py_buffer view;
  if (PyObject_GetBuffer(flat.get(), &view, PyBUF_C_CONTIGUOUS) != 0) check(nullptr, what);
  std::vector<float> out(static_cast<std::size_t>(view.len) / sizeof(float));
  std::memcpy(out.data(), view.buf, out.size() * sizeof(float));
  PyBuffer_Release(&view);
  return out;
}

// A Gymnasium space as an Xplore one: Box (any shape, flattened) or Discrete.
Space to_space(PyObject* numpy, PyObject* space, const std::string& what, std::int64_t& discrete_start,
               std::vector<std::size_t>& shape) {
  Ref type = check(PyObject_GetAttrString(reinterpret_cast<PyObject*>(Py_TYPE(space)), "__name__"), what);
  const std::string kind = PyUnicode_AsUTF8(type.get());
  if (kind == "Discrete") {
    Ref n = check(PyObject_GetAttrString(space, "n"), what);
    Ref start = check(PyObject_GetAttrString(space, "start"), what);
    discrete_start = PyLong_AsLongLong(start.get());
    return Space::discrete(PyLong_AsLongLong(n.get()));
  }
  if (kind == "Box") {
    Ref low = check(PyObject_GetAttrString(space, "low"), what);
    Ref high = check(PyObject_GetAttrString(space, "high"), what);
    Ref dims = check(PyObject_GetAttrString(space, "shape"), what);
    shape.clear();
    for (Py_ssize_t i = 0; i < PyTuple_Size(dims.get()); ++i)
      shape.push_back(PyLong_AsSize_t(PyTuple_GetItem(dims.get(), i)));
    // Xplore's boxes are bounded: an infinite bound becomes float32's largest value
    std::vector<float> lo = floats_of(numpy, low.get(), what), hi = floats_of(numpy, high.get(), what);
    for (auto* v : {&lo, &hi})
      for (float& x : *v)
        if (std::isinf(x)) x = std::copysign(std::numeric_limits<float>::max(), x);
    return Space::box(std::move(lo), std::move(hi));
  }
  throw std::runtime_error(what + " is a " + kind +
                           " space; Xplore takes Box and Discrete (a Dict or Tuple observation: set flatten = true)");
}

class GymnasiumEnv final : public Env {
 public:
  explicit GymnasiumEnv(const Config& c) : name_(c.name) {
    Gil gil;
    try {
      init(c);
    } catch (...) {
      drop_references();
      throw;
    }
  }

  ~GymnasiumEnv() override {
    if (!Py_IsInitialized()) return;
    Gil gil;
    if (env_) Ref(PyObject_CallMethod(env_.get(), "close", nullptr));
    PyErr_Clear();
    drop_references();
  }

 private:
  // Python references drop while the GIL is held, so before the members' own destructors.
  void drop_references() {
    for (Ref* r : {&numpy_, &env_, &reset_, &step_, &act_shape_}) *r = Ref();
  }

  void init(const Config& c) {
    numpy_ = check(PyImport_ImportModule("numpy"), name_ + ": import numpy");
    Ref gymnasium = check(PyImport_ImportModule("gymnasium"), name_ + ": import gymnasium");
    for (const std::string& module : comma_list(c.imports))
      check(PyImport_ImportModule(module.c_str()), name_ + ": import " + module);
    Ref kwargs = c.kwargs ? to_dict(*c.kwargs) : check(PyDict_New(), "kwargs");
    Ref made;
    if (!c.id.empty()) {
      Ref make = check(PyObject_GetAttrString(gymnasium.get(), "make"), name_);
      Ref args = check(Py_BuildValue("(s)", c.id.c_str()), name_);
      made = check(PyObject_Call(make.get(), args.get(), kwargs.get()), name_ + ": gymnasium.make(\"" + c.id + "\")");
    } else {
      const auto colon = c.entry_point.find(':');
      const std::string module = c.entry_point.substr(0, colon), attr = c.entry_point.substr(colon + 1);
      Ref m = check(PyImport_ImportModule(module.c_str()), name_ + ": import " + module);
      Ref callable = check(PyObject_GetAttrString(m.get(), attr.c_str()), name_ + ": " + c.entry_point);
      Ref args = check(PyTuple_New(0), name_);
      made = check(PyObject_Call(callable.get(), args.get(), kwargs.get()), name_ + ": " + c.entry_point + "(...)");
    }
    if (c.flatten) {
      Ref wrappers = check(PyObject_GetAttrString(gymnasium.get(), "wrappers"), name_);
      made = check(PyObject_CallMethod(wrappers.get(), "FlattenObservation", "O", made.get()),
                   name_ + ": FlattenObservation");
    }
    env_ = std::move(made);

    Ref obs_space = check(PyObject_GetAttrString(env_.get(), "observation_space"), name_);
    Ref act_space = check(PyObject_GetAttrString(env_.get(), "action_space"), name_);
    std::vector<std::size_t> obs_shape, act_shape;
    spec_.observation = to_space(numpy_.get(), obs_space.get(), name_ + ": observation_space", obs_start_, obs_shape);
    spec_.action = to_space(numpy_.get(), act_space.get(), name_ + ": action_space", act_start_, act_shape);
    act_shape_ = check(PyTuple_New(static_cast<Py_ssize_t>(act_shape.size())), name_);
    for (std::size_t i = 0; i < act_shape.size(); ++i)
      PyTuple_SetItem(act_shape_.get(), static_cast<Py_ssize_t>(i), PyLong_FromSize_t(act_shape[i]));
    if (obs_shape.size() == 3) spec_.observation_shape = obs_shape;  // an image, channels last
    for (const Space* s : {&spec_.observation, &spec_.action})
      if (const std::string bad = s->validate(); !bad.empty()) throw std::runtime_error(name_ + ": " + bad);

    // the time limit: the manifest's, else the one Gymnasium registered
    int limit = c.max_episode_steps;
    if (limit == 0) {
      Ref spec = check(PyObject_GetAttrString(env_.get(), "spec"), name_);
      if (spec.get() != Py_None) {
        Ref steps = check(PyObject_GetAttrString(spec.get(), "max_episode_steps"), name_);
        if (steps.get() != Py_None) limit = static_cast<int>(PyLong_AsLong(steps.get()));
      }
    }
    if (limit <= 0)
      throw std::runtime_error(name_ + ": the env has no registered time limit; set max_episode_steps");
    spec_.max_episode_steps = limit;
    reset_ = check(PyObject_GetAttrString(env_.get(), "reset"), name_);
    step_ = check(PyObject_GetAttrString(env_.get(), "step"), name_);
    spec_.episode_measures = c.measures;
    measures_.assign(c.measures.size(), std::nan(""));
  }

  // The measures' latest values from an info dict: every key must be there after a step
  // (`required`); reset's info may leave a key out, which then stays NaN until the first step.
  void read_measures(PyObject* info, bool required) {
    for (std::size_t k = 0; k < measures_.size(); ++k) {
      const std::string& key = spec_.episode_measures[k];
      PyObject* value = PyDict_Check(info) ? PyDict_GetItemString(info, key.c_str()) : nullptr;
      if (!value) {
        if (required)
          throw std::runtime_error(name_ + ": step " + std::to_string(steps_) + ": info has no '" + key +
                                   "', which `measures` names (the env must give it at every step)");
        measures_[k] = std::nan("");
        continue;
      }
      Ref number = check(PyNumber_Float(value), name_ + ": info['" + key + "'] is not a number");
      measures_[k] = PyFloat_AsDouble(number.get());
    }
  }


 public:
  const EnvSpec& spec() const override { return spec_; }

  void reset(std::optional<std::uint64_t> seed, std::span<float> observation) override {
    check_size(observation.size(), spec_.observation.dim(), "observation buffer");
    Gil gil;
    // Gymnasium draws an unseeded first reset from the OS; Xplore's envs behave as seed 0
    if (!seed && !started_) seed = 0;
    Ref kwargs = check(PyDict_New(), name_);
    if (seed) {
      Ref s = check(PyLong_FromUnsignedLongLong(*seed), name_);
      PyDict_SetItemString(kwargs.get(), "seed", s.get());
    }
    Ref args = check(PyTuple_New(0), name_);
    Ref out = check(PyObject_Call(reset_.get(), args.get(), kwargs.get()), name_ + ": reset");
    if (!PyTuple_Check(out.get()) || PyTuple_Size(out.get()) != 2)
      throw std::runtime_error(name_ + ": reset returned something other than (observation, info)");
    write_observation(PyTuple_GetItem(out.get(), 0), observation);
    started_ = running_ = true;
    steps_ = 0;
    read_measures(PyTuple_GetItem(out.get(), 1), false);
  }

  StepResult step(std::span<const float> action, std::span<float> observation) override {
    if (!running_)
      throw EnvUsageError(name_ + (started_ ? ": step() after the episode ended; call reset() first" : ": step() before reset()"));
    check_size(action.size(), spec_.action.dim(), "action");
    check_size(observation.size(), spec_.observation.dim(), "observation buffer");
    for (std::size_t i = 0; i < action.size(); ++i)
      if (!std::isfinite(action[i])) throw EnvUsageError(name_ + ": action[" + std::to_string(i) + "] is not finite");
    Gil gil;
    Ref a = to_action(action);
    Ref out = check(PyObject_CallFunctionObjArgs(step_.get(), a.get(), nullptr), name_ + ": step");
    if (!PyTuple_Check(out.get()) || PyTuple_Size(out.get()) != 5)
      throw std::runtime_error(name_ + ": step returned something other than (obs, reward, terminated, truncated, info)");
    write_observation(PyTuple_GetItem(out.get(), 0), observation);
    StepResult r;
    const double reward = PyFloat_AsDouble(PyTuple_GetItem(out.get(), 1));
    if (PyErr_Occurred()) check(nullptr, name_ + ": step's reward");
    r.reward = static_cast<float>(reward);
    r.terminated = PyObject_IsTrue(PyTuple_GetItem(out.get(), 2)) == 1;
    r.truncated = PyObject_IsTrue(PyTuple_GetItem(out.get(), 3)) == 1 || ++steps_ >= spec_.max_episode_steps;
    PyObject* info = PyTuple_GetItem(out.get(), 4);
    if (PyDict_Check(info))
      if (PyObject* success = PyDict_GetItemString(info, "is_success"))
        r.is_success = PyObject_IsTrue(success) == 1 ? 1.0f : 0.0f;
    read_measures(info, true);
    if (r.terminated || r.truncated) running_ = false;
    return r;
  }

  // The latest values of the info keys `measures` names (NaN before a step gave them).
  void measure_episode(std::span<double> out) const override {
    check_size(out.size(), measures_.size(), "measure buffer");
    std::copy(measures_.begin(), measures_.end(), out.begin());
  }

  // Draws at the env's own size (the size asked for is a hint Gymnasium has no way to pass).
  bool render(int, int, Frame& frame) override {
    Gil gil;
    Ref mode = check(PyObject_GetAttrString(env_.get(), "render_mode"), name_);
    if (mode.get() == Py_None) return false;  // made without render_mode: it draws nothing
    Ref image = check(PyObject_CallMethod(env_.get(), "render", nullptr), name_ + ": render");
    if (image.get() == Py_None) return false;
    Ref array = check(PyObject_CallMethod(numpy_.get(), "ascontiguousarray", "Os", image.get(), "uint8"), name_);
    Py_buffer view;
    if (PyObject_GetBuffer(array.get(), &view, PyBUF_C_CONTIGUOUS | PyBUF_ND) != 0) check(nullptr, name_ + ": render");
    const bool rgb = view.ndim == 3 && view.shape[2] == 3;
    if (rgb) {
      frame.height = static_cast<int>(view.shape[0]);
      frame.width = static_cast<int>(view.shape[1]);
      frame.rgb.assign(static_cast<const std::uint8_t*>(view.buf),
                       static_cast<const std::uint8_t*>(view.buf) + view.len);
    }
    PyBuffer_Release(&view);
    if (!rgb) throw std::runtime_error(name_ + ": render returned no (height, width, 3) image; make it with render_mode = \"rgb_array\"");
    return true;
  }

 private:
  void check_size(std::size_t got, std::size_t want, const char* what) const {
    if (got != want)
      throw EnvUsageError(name_ + ": " + what + " has " + std::to_string(got) + " floats, expected " + std::to_string(want));
  }

  Ref to_action(std::span<const float> action) {
    if (spec_.action.is_discrete())
      return check(PyLong_FromLongLong(static_cast<long long>(action[0]) + act_start_), name_);
    Ref list = check(PyList_New(static_cast<Py_ssize_t>(action.size())), name_);
    for (std::size_t i = 0; i < action.size(); ++i)
      PyList_SetItem(list.get(), static_cast<Py_ssize_t>(i), PyFloat_FromDouble(action[i]));
    Ref array = check(PyObject_CallMethod(numpy_.get(), "asarray", "Os", list.get(), "float32"), name_);
    return check(PyObject_CallMethod(array.get(), "reshape", "O", act_shape_.get()), name_);
  }

  void write_observation(PyObject* obs, std::span<float> out) {
    if (spec_.observation.is_discrete()) {
      const long long v = PyLong_AsLongLong(obs);
      if (PyErr_Occurred()) check(nullptr, name_ + ": a Discrete observation");
      out[0] = static_cast<float>(v - obs_start_);
      return;
    }
    const std::vector<float> v = floats_of(numpy_.get(), obs, name_ + ": the observation");
    check_size(v.size(), out.size(), "observation");
    std::copy(v.begin(), v.end(), out.begin());
  }

  std::string name_;
  EnvSpec spec_;
  Ref numpy_, env_, reset_, step_;
  Ref act_shape_;  // the Box action's shape, a tuple
  std::int64_t obs_start_ = 0, act_start_ = 0;
  bool started_ = false, running_ = false;
  int steps_ = 0;
  std::vector<double> measures_;  // the latest values of the info keys `measures` names
};

}  // namespace
}  // namespace xplore::gymnasium_host

extern "C" __attribute__((visibility("default"))) xplore::Env* xplore_gymnasium_host_make(
    const xplore::gymnasium_host::Config& config, std::string& error) {
  try {
    xplore::gymnasium_host::ensure_interpreter(config.python);
    return new xplore::gymnasium_host::GymnasiumEnv(config);
  } catch (const std::exception& e) {
    error = e.what();
    return nullptr;
  }
}
