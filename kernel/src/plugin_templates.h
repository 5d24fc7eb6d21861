// SPDX-License-Identifier: MIT
// The files of kernel/templates/, built into the kernel (kernel/cmake/embed_templates.cmake
// writes plugin_templates.cc from them at configure time).
#pragma once

#include <string>
#include <vector>

namespace xplore::kernel {

struct PluginTemplateFile {
  std::string kind;  // env, explorer or learner
  std::string path;  // in the project, with @NAME@ for the plugin's name
  std::string text;  // with @NAME@, @ID@ and @KIND@ to fill in
};

const std::vector<PluginTemplateFile>& plugin_template_files();

}  // namespace xplore::kernel
