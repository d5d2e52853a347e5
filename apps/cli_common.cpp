#include "cli_common.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "phasebench/core/json_fields.h"

namespace phasebench::cli {

Globals& globals() {
  static Globals g;
  return g;
}

Action& action() {
  static Action a;
  return a;
}
void set_action(Action a) { action() = std::move(a); }

std::string JsonConfig::to_config(const CLI::App* app, bool default_also, bool, std::string) const {
  nlohmann::json j;
  for (const CLI::Option* opt : app->get_options({})) {
    if (opt->get_lnames().empty() || !opt->get_configurable()) continue;
    const std::string name = opt->get_lnames()[0];
    if (opt->count() > 0) j[name] = opt->as<std::string>();
    else if (default_also && !opt->get_default_str().empty()) j[name] = opt->get_default_str();
  }
  return j.dump(2);
}

std::vector<CLI::ConfigItem> JsonConfig::from_config(std::istream& input) const {
  std::stringstream ss;
  ss << input.rdbuf();
  nlohmann::json j = parse_json(ss.str(), "--config");
  if (!j.is_object()) throw CLI::ConversionError("--config: the file must hold a JSON object");
  std::vector<CLI::ConfigItem> out;
  std::function<void(const nlohmann::json&, std::vector<std::string>)> walk =
      [&](const nlohmann::json& o, std::vector<std::string> parents) {
        for (auto it = o.begin(); it != o.end(); ++it) {
          if (it->is_object()) {
            auto p = parents;
            p.push_back(it.key());
            walk(*it, p);
            continue;
          }
          CLI::ConfigItem item;
          item.parents = parents;
          item.name = it.key();
          auto one = [](const nlohmann::json& v) { return v.is_string() ? v.get<std::string>() : v.dump(); };
          if (it->is_array())
            for (auto& v : *it) item.inputs.push_back(one(v));
          else if (it->is_boolean())
            item.inputs.push_back(it->get<bool>() ? "true" : "false");
          else
            item.inputs.push_back(one(*it));
          out.push_back(item);
        }
      };
  walk(j, {});
  return out;
}

void print_json(const nlohmann::json& j) { std::cout << j.dump(2) << std::endl; }

std::uint64_t parse_seed(const std::string& text, const std::string& option) {
  const std::string bad = option + ": \"" + text + "\" is not a whole number in 0 ... 18446744073709551615";
  if (text.empty() || text.size() > 20) throw UsageError(bad);
  std::uint64_t v = 0;
  for (char c : text) {
    if (c < '0' || c > '9') throw UsageError(bad);
    const std::uint64_t d = std::uint64_t(c - '0');
    if (v > (UINT64_MAX - d) / 10) throw UsageError(bad);
    v = v * 10 + d;
  }
  return v;
}

namespace {
bool same_file(const std::filesystem::path& a, const std::filesystem::path& b) {
  std::error_code ec;
  if (std::filesystem::exists(a, ec) && std::filesystem::exists(b, ec)) return std::filesystem::equivalent(a, b, ec);
  return std::filesystem::weakly_canonical(a, ec) == std::filesystem::weakly_canonical(b, ec);
}
}  // namespace

void check_output(const std::string& command, const std::string& option, const std::filesystem::path& out,
                  const std::vector<std::string>& extensions, const std::vector<std::filesystem::path>& inputs) {
  namespace fs = std::filesystem;
  if (out.empty()) throw UsageError(command + " " + option + ": empty path");
  if (!extensions.empty()) {
    std::string ext = out.extension().string(), list;
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    bool ok = false;
    for (const auto& e : extensions) ok |= e == ext, list += (list.empty() ? "" : " or ") + e;
    if (!ok) throw UsageError(command + " " + option + " " + out.string() + ": the file name must end in " + list);
  }
  std::error_code ec;
  if (fs::is_directory(out, ec)) throw UsageError(command + " " + option + " " + out.string() + ": is a folder");
  const fs::path parent = out.parent_path().empty() ? fs::path(".") : out.parent_path();
  if (fs::exists(parent, ec) && !fs::is_directory(parent, ec))
    throw UsageError(command + " " + option + " " + out.string() + ": " + parent.string() + " is not a folder");
  for (const auto& in : inputs)
    if (!in.empty() && same_file(out, in))
      throw UsageError(command + " " + option + " " + out.string() + ": it is an input (" + in.string() + "); write elsewhere");
}

void check_output_folder(const std::string& command, const std::string& option, const std::filesystem::path& dir,
                         const std::vector<std::string>& files, const std::vector<std::filesystem::path>& inputs) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) throw UsageError(command + " " + option + " " + dir.string() + ": is a file, not a folder");
  if (!fs::create_directories(dir, ec) && ec)
    throw UsageError(command + " " + option + " " + dir.string() + ": cannot create the folder (" + ec.message() + ")");
  for (const auto& f : files)
    for (const auto& in : inputs)
      if (!in.empty() && same_file(dir / f, in))
        throw UsageError(command + " " + option + " " + dir.string() + ": it would write " + f + " over the input " + in.string());
}

double check_number(const std::string& option, double v, double lo, double hi) {
  if (!std::isfinite(v) || v < lo || v > hi)
    throw UsageError(option + ": " + format_number(v) + " is not a finite number in [" + format_number(lo) + " ... " + format_number(hi) + "]");
  return v;
}

}  // namespace phasebench::cli
