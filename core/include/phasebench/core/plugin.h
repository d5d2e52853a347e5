#pragma once
// Plugins: our own shared libraries loaded on first use, so that a command pays for a heavy
// dependency (LibTorch: 0.6 s and 290 libraries to load) only when it needs it. A plugin NAME is
// the file libNAME.so, looked for in $PHASEBENCH_PLUGIN_DIR, beside the running executable, in its
// ../lib, and in the build tree's lib/ folder.
#include <string>
#include <vector>

namespace phasebench {

// The address of `symbol` in plugin `name` (loaded once, kept loaded); Error naming every folder
// tried when the library or the symbol is missing.
void* plugin_symbol(const std::string& name, const std::string& symbol);
std::vector<std::string> plugin_search_path();

}  // namespace phasebench
