#include "capture/plugin.h"

#include <dlfcn.h>

#include <filesystem>
#include <map>
#include <mutex>
#include <vector>

namespace pif {
namespace {

namespace fs = std::filesystem;

// The folders a plugin may be in: the executable's, then the build tree's.
std::vector<fs::path> PluginFolders() {
  std::vector<fs::path> folders;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) folders.push_back(exe.parent_path());
#ifdef PIF_PLUGIN_DIR
  if (folders.empty() || folders[0] != fs::path(PIF_PLUGIN_DIR)) folders.push_back(PIF_PLUGIN_DIR);
#endif
  return folders;
}

}  // namespace

Status LoadPlugin(const std::string& name, void** handle) {
  static std::mutex mutex;
  static std::map<std::string, void*> loaded;
  std::lock_guard<std::mutex> lock(mutex);
  if (auto it = loaded.find(name); it != loaded.end()) return *handle = it->second, Status::Ok();
  const std::string file = "pif_" + name + ".so";
  std::string looked, reason;
  for (const fs::path& folder : PluginFolders()) {
    const fs::path path = folder / file;
    looked += (looked.empty() ? "" : ", ") + path.string();
    std::error_code ec;
    if (!fs::exists(path, ec)) continue;
    void* h = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (h) return *handle = loaded[name] = h, Status::Ok();
    if (const char* e = dlerror()) reason = std::string(": ") + e;
  }
  return Status::NotFound(file + " (the " + name + " plugin) is not in " + looked + reason +
                          "; build the project (ninja -C build) to make it");
}

Status PluginSymbol(void* handle, const char* symbol, void** address) {
  dlerror();
  *address = dlsym(handle, symbol);
  if (!*address)
    return Status::Internal(std::string("plugin symbol ") + symbol +
                            " is missing (a stale plugin: rebuild the project)");
  return Status::Ok();
}

Status LoadPluginSymbols(const std::string& name,
                         std::initializer_list<std::pair<const char*, void**>> symbols) {
  void* handle = nullptr;
  if (Status s = LoadPlugin(name, &handle); !s.ok()) return s;
  for (const auto& [symbol, address] : symbols)
    if (Status s = PluginSymbol(handle, symbol, address); !s.ok()) return s;
  return Status::Ok();
}

}  // namespace pif
