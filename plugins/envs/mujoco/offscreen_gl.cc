// SPDX-License-Identifier: MIT
// An EGL context without a window: libEGL opened with dlopen, Mesa's surfaceless platform
// tried first, then the first EGL device, then the default display.
#include "offscreen_gl.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <dlfcn.h>

#include <cstdio>
#include <stdexcept>
#include <string>

namespace xplore::mujoco {
namespace {

const char* kPackages = "offscreen rendering needs EGL and Mesa's drivers (Debian: libegl1, libegl-mesa0, libgl1-mesa-dri)";

struct Egl {
  PFNEGLGETPROCADDRESSPROC get_proc = nullptr;
  PFNEGLGETERRORPROC get_error = nullptr;
  PFNEGLGETDISPLAYPROC get_display = nullptr;
  PFNEGLINITIALIZEPROC initialize = nullptr;
  PFNEGLCHOOSECONFIGPROC choose_config = nullptr;
  PFNEGLBINDAPIPROC bind_api = nullptr;
  PFNEGLCREATECONTEXTPROC create_context = nullptr;
  PFNEGLMAKECURRENTPROC make_current = nullptr;
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;
  std::string error;  // why there is no context, when there is none
};

template <class F>
void bind(void* lib, const char* name, F& f) {
  f = reinterpret_cast<F>(dlsym(lib, name));
  if (!f) throw std::runtime_error(std::string(kPackages) + ": libEGL lacks " + name);
}

std::string hex(EGLint code) {
  char text[16];
  std::snprintf(text, sizeof text, "0x%04x", static_cast<unsigned>(code));
  return text;
}

// Displays to try, in order: surfaceless Mesa, the first device, the default display.
EGLDisplay open_display(Egl& egl) {
  auto platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(egl.get_proc("eglGetPlatformDisplayEXT"));
  EGLint major = 0, minor = 0;
  if (platform_display) {
    EGLDisplay d = platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (d != EGL_NO_DISPLAY && egl.initialize(d, &major, &minor)) return d;
    auto query_devices = reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(egl.get_proc("eglQueryDevicesEXT"));
    EGLDeviceEXT device;
    EGLint n = 0;
    if (query_devices && query_devices(1, &device, &n) && n > 0) {
      d = platform_display(EGL_PLATFORM_DEVICE_EXT, device, nullptr);
      if (d != EGL_NO_DISPLAY && egl.initialize(d, &major, &minor)) return d;
    }
  }
  EGLDisplay d = egl.get_display(EGL_DEFAULT_DISPLAY);
  if (d != EGL_NO_DISPLAY && egl.initialize(d, &major, &minor)) return d;
  throw std::runtime_error(std::string(kPackages) + ": no EGL display could be initialised (EGL error " +
                           hex(egl.get_error()) + ")");
}

void create(Egl& egl) {
  // RTLD_GLOBAL: MuJoCo's own GL loader finds eglGetProcAddress in the global namespace
  void* lib = dlopen("libEGL.so.1", RTLD_NOW | RTLD_GLOBAL);
  if (!lib) throw std::runtime_error(std::string(kPackages) + ": " + dlerror());
  bind(lib, "eglGetProcAddress", egl.get_proc);
  bind(lib, "eglGetError", egl.get_error);
  bind(lib, "eglGetDisplay", egl.get_display);
  bind(lib, "eglInitialize", egl.initialize);
  bind(lib, "eglChooseConfig", egl.choose_config);
  bind(lib, "eglBindAPI", egl.bind_api);
  bind(lib, "eglCreateContext", egl.create_context);
  bind(lib, "eglMakeCurrent", egl.make_current);
  egl.display = open_display(egl);
  const EGLint attributes[] = {EGL_RED_SIZE,   8, EGL_GREEN_SIZE,      8,  EGL_BLUE_SIZE,       8,
                               EGL_ALPHA_SIZE, 8, EGL_DEPTH_SIZE,      24, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT,
                               EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_NONE};
  EGLConfig config;
  EGLint found = 0;
  if (!egl.choose_config(egl.display, attributes, &config, 1, &found) || found < 1)
    throw std::runtime_error(std::string(kPackages) + ": no EGL config with desktop OpenGL and a depth buffer");
  if (!egl.bind_api(EGL_OPENGL_API)) throw std::runtime_error(std::string(kPackages) + ": EGL has no desktop OpenGL");
  egl.context = egl.create_context(egl.display, config, EGL_NO_CONTEXT, nullptr);
  if (egl.context == EGL_NO_CONTEXT)
    throw std::runtime_error(std::string(kPackages) + ": eglCreateContext failed (EGL error " + hex(egl.get_error()) + ")");
}

Egl& instance() {
  static Egl egl = [] {
    Egl e;
    try {
      create(e);
    } catch (const std::exception& ex) {
      e.error = ex.what();
    }
    return e;
  }();
  return egl;
}

std::mutex& render_mutex() {
  static std::mutex m;
  return m;
}

}  // namespace

OffscreenGl::Scope::Scope() : lock_(render_mutex()) {
  Egl& egl = instance();
  if (!egl.error.empty()) throw std::runtime_error(egl.error);
  if (!egl.make_current(egl.display, EGL_NO_SURFACE, EGL_NO_SURFACE, egl.context))
    throw std::runtime_error(std::string(kPackages) + ": eglMakeCurrent failed (EGL error " + hex(egl.get_error()) + ")");
}

OffscreenGl::Scope::~Scope() {
  Egl& egl = instance();
  egl.make_current(egl.display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
}

}  // namespace xplore::mujoco
