// SPDX-License-Identifier: MIT
// One process-wide OpenGL context for offscreen rendering, with no display: EGL on Mesa's
// surfaceless platform (llvmpipe on a machine without a GPU), or an EGL device.
#pragma once

#include <mutex>

namespace xplore::mujoco {

// EGL is opened at run time (dlopen), so the plugin loads and simulates on machines
// without it; only rendering needs it.
class OffscreenGl {
 public:
  // Makes the context current on this thread for the life of the object and holds a
  // lock, so renders from several threads take turns. Throws std::runtime_error naming
  // what is missing (the Debian packages) when no context can be made.
  class Scope {
   public:
    Scope();
    ~Scope();
    Scope(const Scope&) = delete;
    Scope& operator=(const Scope&) = delete;

   private:
    std::unique_lock<std::mutex> lock_;
  };
};

}  // namespace xplore::mujoco
