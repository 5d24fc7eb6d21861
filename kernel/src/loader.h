// SPDX-License-Identifier: MIT
// Finds plugin .so files, checks their handshake and registers their components.
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "xplore/plugin.h"

namespace boost::dll {
class shared_library;
}

namespace xplore::kernel {

// A plugin library that loaded and passed the handshake.
struct LoadedPlugin {
  std::filesystem::path path;
  std::string name, version, sdk_version;
  std::string sha256;  // of the file as loaded, recorded in every run folder
  std::shared_ptr<boost::dll::shared_library> library;  // held by every object it makes
  const ComponentRegistry* components = nullptr;
};

// A library that did not load, with the reason.
struct LoadFailure {
  std::filesystem::path path;
  std::string reason;
};

// A registered component: its entry in its plugin, and the plugin that keeps it alive.
struct ComponentRef {
  const ComponentEntry* entry = nullptr;
  std::shared_ptr<const LoadedPlugin> plugin;
};

// Thrown for an unknown id; the message carries a suggestion and the known ids.
class UnknownComponent : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class PluginLoader {
 public:
  // The default search path: XPLORE_PLUGIN_PATH (colon separated), then the install
  // folder beside the running binary (<prefix>/lib/xplore/plugins).
  static std::vector<std::filesystem::path> default_search_path();

  // Loads every *.so in each folder (not recursive), in order. Failures are recorded and
  // loading goes on. A folder that does not exist is skipped.
  void load_folders(const std::vector<std::filesystem::path>& folders);

  // Loads one library; returns false (and records why) when it fails. A file or folder
  // that anyone may write to is refused unless allowed (--allow-writable-plugins).
  bool load_file(const std::filesystem::path& file);
  void set_allow_writable(bool allow) { allow_writable_ = allow; }

  const std::vector<std::shared_ptr<const LoadedPlugin>>& plugins() const { return plugins_; }
  const std::vector<LoadFailure>& failures() const { return failures_; }

  // The component with this id and kind; throws UnknownComponent (with did-you-mean)
  // otherwise, or when the id exists with another kind.
  ComponentRef find(const std::string& id, ComponentKind kind) const;
  // Every registered component of a kind, sorted by id.
  std::vector<ComponentRef> components(ComponentKind kind) const;
  // Every id of a kind.
  std::vector<std::string> ids(ComponentKind kind) const;

 private:
  bool already_loaded(const std::filesystem::path& canonical) const;
  std::vector<std::shared_ptr<const LoadedPlugin>> plugins_;
  std::vector<LoadFailure> failures_;
  std::map<std::string, ComponentRef> by_id_;
  bool allow_writable_ = false;
};

// Checks a descriptor against this kernel; empty when it matches, else the reason with
// both sides' values.
std::string check_handshake(const PluginDescriptor& d);

}  // namespace xplore::kernel
