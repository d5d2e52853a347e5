#include "phasebench/core/plugin.h"

#include <dlfcn.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>

#include "phasebench/core/error.h"

namespace phasebench {
namespace fs = std::filesystem;

std::vector<std::string> plugin_search_path() {
  std::vector<std::string> dirs;
  if (const char* e = std::getenv("PHASEBENCH_PLUGIN_DIR"); e && *e) dirs.push_back(e);
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    dirs.push_back(exe.parent_path().string());
    dirs.push_back((exe.parent_path().parent_path() / "lib").string());
  }
  dirs.push_back(PHASEBENCH_PLUGIN_DIR_DEFAULT);
  return dirs;
}

void* plugin_symbol(const std::string& name, const std::string& symbol) {
  static std::mutex mu;
  static std::map<std::string, void*> handles;
  std::lock_guard<std::mutex> lock(mu);
  void*& handle = handles[name];
  if (!handle) {
    std::string tried, last_error;
    for (const auto& d : plugin_search_path()) {
      const fs::path f = fs::path(d) / ("lib" + name + ".so");
      tried += (tried.empty() ? "" : ", ") + d;
      if (!fs::exists(f)) continue;
      // RTLD_GLOBAL: the plugin's LibTorch symbols stay resolvable for what it loads in turn.
      handle = dlopen(f.c_str(), RTLD_NOW | RTLD_GLOBAL);
      if (handle) break;
      last_error = dlerror();
    }
    if (!handle)
      throw Error("plugin lib" + name + ".so " + (last_error.empty() ? "not found (looked in " + tried + "); build it with `make`" : "failed to load: " + last_error));
  }
  dlerror();
  void* s = dlsym(handle, symbol.c_str());
  if (!s) throw Error("plugin lib" + name + ".so has no symbol " + symbol);
  return s;
}

}  // namespace phasebench
