// SPDX-License-Identifier: MIT
// Plugin loading with Boost.DLL: handshake first, then the component table.
#include "loader.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include <dlfcn.h>

#include <boost/dll/runtime_symbol_info.hpp>
#include <boost/dll/shared_library.hpp>

#include "sha256.h"
#include "suggest.h"

namespace fs = std::filesystem;

namespace xplore::kernel {

std::vector<fs::path> PluginLoader::default_search_path() {
  std::vector<fs::path> out;
  if (const char* env = std::getenv("XPLORE_PLUGIN_PATH")) {
    std::stringstream ss(env);
    std::string item;
    while (std::getline(ss, item, ':'))
      if (!item.empty()) out.emplace_back(item);
  }
  // <prefix>/bin/xplore -> <prefix>/<the plugin install folder>, which is where the build
  // puts them too (lib/xplore/plugins, or lib/x86_64-linux-gnu/xplore/plugins when
  // GNUInstallDirs picks Debian's multiarch folder, as it does for a /usr prefix)
  std::error_code ec;
  const fs::path exe = boost::dll::program_location(ec);
  if (!ec) out.push_back(exe.parent_path().parent_path() / XPLORE_PLUGIN_INSTALL_DIR);
  return out;
}

std::string check_handshake(const PluginDescriptor& d) {
  std::ostringstream why;
  if (d.abi_version != kAbiVersion) {
    why << "plugin ABI version " << d.abi_version << " does not match the kernel's ABI version " << kAbiVersion
        << " (rebuild the plugin against this SDK)";
    return why.str();
  }
  if (d.descriptor_size < sizeof(PluginDescriptor)) {
    why << "plugin descriptor is " << d.descriptor_size << " bytes, the kernel expects " << sizeof(PluginDescriptor);
    return why.str();
  }
  int major = -1, minor = -1, patch = -1;
  const std::string sdk = d.sdk_version ? d.sdk_version : "";
  if (std::sscanf(sdk.c_str(), "%d.%d.%d", &major, &minor, &patch) != 3) {
    return "plugin reports an unreadable SDK version '" + sdk + "'";
  }
  if (major != kSdkVersionMajor || minor > kSdkVersionMinor) {
    why << "plugin was built against SDK " << sdk << "; this kernel provides SDK " << kSdkVersion
        << " (needs the same major version and a minor version no newer than the kernel's)";
    return why.str();
  }
  const std::string tool = d.toolchain ? d.toolchain : "";
  if (tool != kToolchainTag) {
    why << "plugin toolchain '" << tool << "' (" << (d.compiler ? d.compiler : "?") << ") does not match the kernel's '"
        << kToolchainTag << "' (" << kCompilerFamily << "): C++ objects cannot cross between them";
    return why.str();
  }
  if (!d.components) return "plugin descriptor has no component table";
  return "";
}

bool PluginLoader::already_loaded(const fs::path& canonical) const {
  return std::any_of(plugins_.begin(), plugins_.end(), [&](const auto& p) { return p->path == canonical; });
}

void PluginLoader::load_folders(const std::vector<fs::path>& folders) {
  for (const auto& folder : folders) {
    std::error_code ec;
    if (!fs::is_directory(folder, ec)) continue;
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(folder, ec))
      if (e.path().extension() == ".so" && e.is_regular_file()) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const auto& f : files) load_file(f);
  }
}

namespace {

// Why a plugin file may not be trusted: it, or the folder it is in, is world-writable.
std::string writable_by_others(const fs::path& file) {
  for (const fs::path& p : {file, file.parent_path()}) {
    std::error_code ec;
    const auto perms = fs::status(p, ec).permissions();
    if (ec || (perms & fs::perms::others_write) == fs::perms::none) continue;
    char mode[8];
    std::snprintf(mode, sizeof mode, "%04o", static_cast<unsigned>(perms) & 07777u);
    return "refused: " + std::string(p == file ? "the file" : "its folder") + " " + p.string() +
           " is world-writable (mode " + mode + "), so anyone on this machine could change the code it loads; run "
           "chmod o-w " + p.string() + ", or pass --allow-writable-plugins";
  }
  return "";
}

}  // namespace

bool PluginLoader::load_file(const fs::path& file) {
  std::error_code fec;
  const fs::path canonical = fs::weakly_canonical(file, fec);
  if (already_loaded(canonical)) return true;
  auto fail = [&](std::string reason) {
    failures_.push_back({canonical, std::move(reason)});
    return false;
  };
  if (!fs::exists(canonical)) return fail("no such file");
  if (!allow_writable_)
    if (auto why = writable_by_others(canonical); !why.empty()) return fail(why);
  std::string digest;
  try {
    digest = sha256_hex_of_file(canonical);
  } catch (const std::exception& e) {
    return fail(e.what());
  }

  auto lib = std::make_shared<boost::dll::shared_library>();
  boost::dll::fs::error_code ec;
  lib->load(canonical, ec, boost::dll::load_mode::rtld_now | boost::dll::load_mode::rtld_local);
  if (ec || !lib->is_loaded()) {
    const char* detail = dlerror();
    return fail("not a loadable shared library: " + (detail ? std::string(detail) : ec.message()));
  }
  if (!lib->has(kEntryPointSymbol))
    return fail(std::string("no entry point: the library does not export '") + kEntryPointSymbol +
                "' (define the plugin with XPLORE_PLUGIN)");

  const PluginDescriptor* d = nullptr;
  try {
    d = lib->get<const PluginDescriptor*()>(kEntryPointSymbol)();
  } catch (const std::exception& e) {
    return fail(std::string("entry point threw: ") + e.what());
  }
  if (!d) return fail("entry point returned no descriptor");
  if (auto why = check_handshake(*d); !why.empty()) return fail("handshake refused: " + why);

  auto plugin = std::make_shared<LoadedPlugin>();
  plugin->path = canonical;
  plugin->name = d->plugin_name ? d->plugin_name : "?";
  plugin->version = d->plugin_version ? d->plugin_version : "?";
  plugin->sdk_version = d->sdk_version;
  plugin->sha256 = digest;
  plugin->library = lib;
  try {
    plugin->components = d->components();
  } catch (const std::exception& e) {
    return fail("plugin '" + plugin->name + "' failed while registering its components: " + e.what());
  } catch (...) {
    return fail("plugin '" + plugin->name + "' failed while registering its components (unknown exception)");
  }
  if (!plugin->components) return fail("plugin '" + plugin->name + "' returned no component table");

  std::shared_ptr<const LoadedPlugin> shared = plugin;
  for (const auto& entry : plugin->components->entries()) {
    auto it = by_id_.find(entry.id);
    if (it != by_id_.end()) {
      failures_.push_back({canonical, "duplicate component id '" + entry.id + "': already registered by plugin '" +
                                          it->second.plugin->name + "' (" + it->second.plugin->path.string() +
                                          "); this one is ignored"});
      continue;
    }
    by_id_[entry.id] = ComponentRef{&entry, shared};
  }
  plugins_.push_back(shared);
  return true;
}

ComponentRef PluginLoader::find(const std::string& id, ComponentKind kind) const {
  auto it = by_id_.find(id);
  if (it != by_id_.end() && it->second.entry->kind == kind) return it->second;
  const auto known = ids(kind);
  std::string msg;
  if (it != by_id_.end())
    msg = "'" + id + "' is a " + component_kind_name(it->second.entry->kind) + ", not a " + component_kind_name(kind);
  else
    msg = std::string("unknown ") + component_kind_name(kind) + " id '" + id + "'" + did_you_mean(id, known);
  msg += "; known " + std::string(component_kind_name(kind)) + "s: ";
  if (known.empty()) msg += "none (no plugin of that kind loaded; see `xplore plugins`)";
  for (std::size_t i = 0; i < known.size(); ++i) msg += (i ? ", " : "") + known[i];
  throw UnknownComponent(msg);
}

std::vector<ComponentRef> PluginLoader::components(ComponentKind kind) const {
  std::vector<ComponentRef> out;
  for (const auto& [id, ref] : by_id_)
    if (ref.entry->kind == kind) out.push_back(ref);
  return out;
}

std::vector<std::string> PluginLoader::ids(ComponentKind kind) const {
  std::vector<std::string> out;
  for (const auto& [id, ref] : by_id_)
    if (ref.entry->kind == kind) out.push_back(id);
  return out;
}

}  // namespace xplore::kernel
