#pragma once
// Where phasebench's own files are: the source tree (configs, models) and how paths are shown in
// reports, so that a committed report carries no absolute path of the machine that made it.
#include <filesystem>
#include <string>

namespace phasebench {

std::filesystem::path source_dir();  // the repository root this build was configured from
std::filesystem::path models_dir();  // $PHASEBENCH_MODELS, else source_dir() / "models"
// A path inside the repository as relative to its root ("models/lista/t4-blind"); others unchanged.
std::string repo_relative(const std::filesystem::path& p);
// A model named "NAME" (no '/') is models_dir() / family / NAME; anything else is a folder path.
std::filesystem::path resolve_model(const std::string& family, const std::string& name_or_dir);

}  // namespace phasebench
