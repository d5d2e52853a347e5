#pragma once
// Shared pieces of the phasebench command line: global options, JSON config files for CLI11, and
// the registration function each command file provides.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "phasebench/core/image.h"

namespace phasebench::cli {

struct Globals {
  std::uint64_t seed = 1;
  bool seed_given = false;  // commands whose seed comes from elsewhere (a spec) refuse a --seed
  int threads = 0;
  std::string log_level = "info";
};
Globals& globals();

// Runs after parsing: the action of the chosen subcommand.
using Action = std::function<void()>;
void set_action(Action a);
Action& action();

// `--config FILE`: a JSON object whose keys are option names, nested by subcommand, e.g.
// {"seed": 3, "psf": {"psi": 2.5, "camera": "thesis-kowa"}}.
class JsonConfig : public CLI::Config {
 public:
  std::string to_config(const CLI::App* app, bool default_also, bool write_description,
                        std::string prefix) const override;
  std::vector<CLI::ConfigItem> from_config(std::istream& input) const override;
};

// A seed written in decimal, exactly: 0 ... 2^64 - 1; anything else (a sign, a fraction, an
// exponent, a larger value) is a UsageError naming `option`.
std::uint64_t parse_seed(const std::string& text, const std::string& option);

// Output checks before any work: the extension is one of `extensions` (empty: any), the folder
// exists or can be made, and no output resolves to an input (the same path, a symbolic or a hard
// link to it). `command` names the command in messages.
void check_output(const std::string& command, const std::string& option, const std::filesystem::path& out,
                  const std::vector<std::string>& extensions, const std::vector<std::filesystem::path>& inputs);
// The same for a folder a command writes files into: none of `files` inside it may be an input.
void check_output_folder(const std::string& command, const std::string& option, const std::filesystem::path& dir,
                         const std::vector<std::string>& files, const std::vector<std::filesystem::path>& inputs);
// A finite number within [lo, hi], else a UsageError naming the option.
double check_number(const std::string& option, double v, double lo, double hi);

// Prints JSON to stdout (pretty) with NaN/inf turned into null.
void print_json(const nlohmann::json& j);
double json_number_or_null_guard(double v);

void register_metrics(CLI::App& app);
void register_optics(CLI::App& app);
void register_reproduce(CLI::App& app);
void register_reproduce_imaging(CLI::App& reproduce);  // under `reproduce`
void register_simulate(CLI::App& app);
void register_dataset(CLI::App& app);
void register_sparse(CLI::App& app);  // sparse train
void register_methods(CLI::App& app);  // restore, depth (every registered method)
void register_bench(CLI::App& app);   // bench, regress, instructions
void register_render(CLI::App& app);
void register_train(CLI::App& app);   // train lista, train fcn, fcn evaluate (through the LibTorch plugin)
void register_applications(CLI::App& app);  // refocus, pointcloud

void register_reproduce_tables(CLI::App& reproduce);  // reproduce sparse, reproduce lista (suites)

}  // namespace phasebench::cli
