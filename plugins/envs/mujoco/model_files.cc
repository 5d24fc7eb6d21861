// SPDX-License-Identifier: MIT
// Locating the MJCF models: beside the plugin's own .so, or in a folder the manifest names.
#include "model_files.h"

#include <dlfcn.h>

#include <stdexcept>

#include "xplore/params.h"

namespace xplore::mujoco {

std::filesystem::path default_model_dir() {
  // dladdr on a function of this library gives the path of the file it was loaded from
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&default_model_dir), &info) == 0 || info.dli_fname == nullptr) {
    return std::filesystem::path("mujoco_models");
  }
  std::error_code ec;
  std::filesystem::path self = std::filesystem::canonical(info.dli_fname, ec);
  if (ec) self = info.dli_fname;
  return self.parent_path() / "mujoco_models";
}

std::filesystem::path find_model(const std::string& file, const std::string& model_dir) {
  const std::filesystem::path dir = model_dir.empty() ? default_model_dir() : std::filesystem::path(model_dir);
  const std::filesystem::path path = dir / file;
  if (!std::filesystem::exists(path)) {
    if (!model_dir.empty()) {
      throw ParamError("model_dir", "MuJoCo model " + file + " not found in " + dir.string() +
                                        " (the folder named by model_dir)");
    }
    throw std::runtime_error("MuJoCo model " + file + " not found in " + dir.string() +
                             " (the folder beside the plugin; set model_dir to look elsewhere)");
  }
  return path;
}

}  // namespace xplore::mujoco
