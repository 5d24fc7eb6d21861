// SPDX-License-Identifier: MIT
// `xplore new` (new_plugin.h): the templates with the plugin's name and id filled in.
#include "new_plugin.h"

#include <fstream>
#include <regex>
#include <stdexcept>

#include "plugin_templates.h"

namespace xplore::kernel {
namespace fs = std::filesystem;

namespace {

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  for (std::size_t at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size()))
    text.replace(at, from.size(), to);
  return text;
}

}  // namespace

const std::vector<std::string>& plugin_kinds() {
  static const std::vector<std::string> kinds = {"env", "explorer", "learner"};
  return kinds;
}

std::string new_component_id(const std::string& kind, const std::string& name) {
  if (kind == "env") return name + "/Line-v0";
  if (kind == "explorer") return name + "/noisy_greedy-v1";
  return name + "/linear_q-v1";
}

std::vector<fs::path> write_plugin_project(const std::string& kind, const std::string& name, const fs::path& dir) {
  bool known = false;
  for (const auto& k : plugin_kinds()) known = known || k == kind;
  if (!known) throw std::invalid_argument("unknown kind '" + kind + "': xplore new makes an env, an explorer or a learner");
  // the name becomes a CMake target, a file name, a plugin name and an id prefix
  if (!std::regex_match(name, std::regex("[a-z][a-z0-9_]{0,63}")))
    throw std::invalid_argument("the name '" + name + "' must be a lower-case identifier (a-z, 0-9, _), such as my_" + kind);
  if (fs::exists(dir) && (!fs::is_directory(dir) || !fs::is_empty(dir)))
    throw std::invalid_argument(dir.string() + " exists and is not an empty folder: nothing was written");
  fs::create_directories(dir);
  std::vector<fs::path> written;
  for (const PluginTemplateFile& t : plugin_template_files()) {
    if (t.kind != kind) continue;
    const fs::path path = dir / replaced(t.path, "@NAME@", name);
    std::string text = replaced(t.text, "@NAME@", name);
    text = replaced(text, "@ID@", new_component_id(kind, name));
    text = replaced(text, "@KIND@", kind);
    std::ofstream out(path, std::ios::binary);
    out << text;
    if (!out.flush()) throw std::runtime_error("cannot write " + path.string());
    written.push_back(path);
  }
  return written;
}

}  // namespace xplore::kernel
