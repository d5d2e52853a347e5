#pragma once
// The method registry: every built-in method, by name, with a factory that reads its options
// through the strict JSON reader (unknown options and wrong types are errors naming the field) and
// takes its defaults from the family's own options struct. The CLI's `restore` / `depth` and the
// leaderboard harness both make methods here, so a method is added once:
//
//   methods/NAME/           the family: its library and one adapter file, methods.cpp, with
//                           void register_NAME_methods(methods::Registry& r) {
//                             r.add("NAME", Task::Restore, "one line for --help", [](auto& id, auto& o) {
//                               return std::make_unique<MyMethod>(id, o.integer("stride", 1, 8, MyOptions{}.stride));
//                             });
//                           }
//   methods/builtin.cpp     one line: register_NAME_methods(r);
//
// Presets are names for a method with some options fixed (lista-t4 = lista with model t4-blind).
// Methods that need LibTorch live in a plugin (libphasebench_torch.so) that is loaded the first
// time one of them is made, so commands that never touch a network never load LibTorch.
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "phasebench/core/json_fields.h"
#include "phasebench/methods/method.h"

namespace phasebench::methods {

// Makes a method with the given id from its options (read them all through `options`).
using Factory = std::function<std::unique_ptr<Method>(const std::string& id, JsonFields& options)>;

struct MethodInfo {
  std::string name;
  std::optional<Task> task;      // none: either (external methods say which in their spec)
  std::string summary;           // one line for --help and the README
  Factory make;                  // empty for presets and for plugin methods not loaded yet
  std::string base;              // presets: the method they configure
  nlohmann::json fixed;          // presets: the options they set
  std::string plugin;            // methods a plugin registers: its library (e.g. "phasebench_torch")
};

// How option names appear in messages: as JSON fields ("methods[2].stride") or as the CLI's flags
// ("--stride"), whose names are the option names with '_' written '-'.
enum class OptionStyle { Json, CliFlags };

class Registry {
 public:
  void add(const std::string& name, std::optional<Task> task, const std::string& summary, Factory make);
  void add_preset(const std::string& name, const std::string& base, nlohmann::json fixed, const std::string& summary);
  // A method that `plugin` registers when loaded (its library exports phasebench_register_methods).
  void add_plugin_method(const std::string& name, Task task, const std::string& summary, const std::string& plugin);

  const MethodInfo& info(const std::string& name) const;  // UsageError listing the known names
  bool has(const std::string& name) const { return entries_.count(name) > 0; }
  std::vector<const MethodInfo*> list(std::optional<Task> task = std::nullopt) const;  // by name
  std::vector<std::string> names(std::optional<Task> task = std::nullopt) const;

  // spec: {"method": NAME, "id": ID (default NAME), options...}. `where` names the spec in
  // messages ("methods[2]", or "restore" with CLI flags).
  std::unique_ptr<Method> make(const nlohmann::json& spec, const std::string& where,
                               OptionStyle style = OptionStyle::Json) const;

 private:
  void load_plugin(const std::string& plugin) const;
  std::map<std::string, MethodInfo> entries_;
  mutable std::map<std::string, bool> loaded_plugins_;
};

// The registry with every built-in method, made on first use, and a method from it (both in
// methods/builtin.cpp: link phasebench::methods).
Registry& registry();
std::unique_ptr<Method> make_method(const nlohmann::json& spec, const std::string& where = "method",
                                    OptionStyle style = OptionStyle::Json);

// What a plugin exports: extern "C" void phasebench_register_methods(phasebench::methods::Registry&).
using PluginRegisterFn = void (*)(Registry&);
constexpr const char* kPluginRegisterSymbol = "phasebench_register_methods";

}  // namespace phasebench::methods
