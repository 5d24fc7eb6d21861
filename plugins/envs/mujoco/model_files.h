// SPDX-License-Identifier: MIT
// Where the plugin's MJCF models are found at run time.
#pragma once

#include <filesystem>
#include <string>

namespace xplore::mujoco {

// The folder `mujoco_models` beside the shared library (or program) this code is part of,
// found through dladdr; the build tree and the install tree lay it out alike.
std::filesystem::path default_model_dir();

// The path of model `file` inside `model_dir`, or inside default_model_dir() when
// `model_dir` is empty. Throws when the file is absent: ParamError on model_dir when the
// folder was given, std::runtime_error otherwise.
std::filesystem::path find_model(const std::string& file, const std::string& model_dir);

}  // namespace xplore::mujoco
