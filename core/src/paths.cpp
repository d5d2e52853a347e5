#include "phasebench/core/paths.h"

#include <cstdlib>

namespace phasebench {
namespace fs = std::filesystem;

fs::path source_dir() { return PHASEBENCH_SOURCE_DIR_DEFAULT; }

fs::path models_dir() {
  if (const char* e = std::getenv("PHASEBENCH_MODELS"); e && *e) return e;
  return source_dir() / "models";
}

std::string repo_relative(const fs::path& p) {
  std::error_code ec;
  const fs::path abs = fs::weakly_canonical(fs::absolute(p), ec);
  const fs::path root = fs::weakly_canonical(source_dir(), ec);
  if (ec) return p.string();
  const fs::path rel = abs.lexically_relative(root);
  if (rel.empty() || *rel.begin() == "..") return p.string();
  return rel.string();
}

fs::path resolve_model(const std::string& family, const std::string& name_or_dir) {
  if (name_or_dir.find('/') == std::string::npos) return models_dir() / family / name_or_dir;
  return name_or_dir;
}

}  // namespace phasebench
