#include "phasebench/methods/registry.h"

#include <spdlog/spdlog.h>

#include "phasebench/core/error.h"
#include "phasebench/core/plugin.h"

namespace phasebench::methods {
using nlohmann::json;

void Registry::add(const std::string& name, std::optional<Task> task, const std::string& summary, Factory make) {
  MethodInfo& m = entries_[name];
  m = MethodInfo{name, task, summary, std::move(make), {}, json::object(), m.plugin};
}

void Registry::add_preset(const std::string& name, const std::string& base, json fixed, const std::string& summary) {
  const MethodInfo& b = info(base);
  entries_[name] = MethodInfo{name, b.task, summary, {}, base, std::move(fixed), {}};
}

void Registry::add_plugin_method(const std::string& name, Task task, const std::string& summary, const std::string& plugin) {
  entries_[name] = MethodInfo{name, task, summary, {}, {}, json::object(), plugin};
}

const MethodInfo& Registry::info(const std::string& name) const {
  auto it = entries_.find(name);
  if (it == entries_.end()) {
    std::string all;
    for (const auto& n : names()) all += (all.empty() ? "" : ", ") + n;
    throw UsageError("unknown method \"" + name + "\" (known: " + all + ")");
  }
  return it->second;
}

std::vector<const MethodInfo*> Registry::list(std::optional<Task> task) const {
  std::vector<const MethodInfo*> v;
  for (const auto& [n, m] : entries_)
    if (!task || !m.task || *m.task == *task) v.push_back(&m);
  return v;
}

std::vector<std::string> Registry::names(std::optional<Task> task) const {
  std::vector<std::string> v;
  for (const MethodInfo* m : list(task)) v.push_back(m->name);
  return v;
}

void Registry::load_plugin(const std::string& plugin) const {
  if (loaded_plugins_[plugin]) return;
  auto fn = reinterpret_cast<PluginRegisterFn>(plugin_symbol(plugin, kPluginRegisterSymbol));
  // The plugin fills in the factories of the names registered for it here.
  fn(const_cast<Registry&>(*this));
  loaded_plugins_[plugin] = true;
}

std::unique_ptr<Method> Registry::make(const json& spec, const std::string& where, OptionStyle style) const {
  if (!spec.is_object() || !spec.contains("method") || !spec["method"].is_string()) {
    std::string all;
    for (const auto& n : names()) all += (all.empty() ? "" : ", ") + n;
    throw ConfigError(where + ".method: required, one of " + all);
  }
  const std::string name = spec["method"].get<std::string>();
  const MethodInfo* m = &info(name);
  json options = spec;
  options.erase("method");
  std::string id = name;
  if (options.contains("id")) {
    if (!options["id"].is_string() || options["id"].get<std::string>().empty())
      throw ConfigError(where + ".id: must be a non-empty string");
    id = options["id"].get<std::string>();
    options.erase("id");
  }
  if (!m->base.empty()) {  // a preset: its fixed options, then the base method
    for (auto it = m->fixed.begin(); it != m->fixed.end(); ++it) {
      if (options.contains(it.key()) && options[it.key()] != it.value()) {
        const std::string opt = style == OptionStyle::CliFlags ? "--" + it.key() : it.key();
        throw ConfigError(where + " " + opt + ": method " + name + " fixes it to " + it.value().dump() + "; use method " + m->base +
                          " to choose it");
      }
      options[it.key()] = it.value();
    }
    m = &info(m->base);
  }
  if (!m->make && !m->plugin.empty()) {
    load_plugin(m->plugin);
    m = &info(m->name);
  }
  if (!m->make) throw Error("method " + m->name + ": registered without a factory");
  const JsonFields::Naming naming = style == OptionStyle::CliFlags ? JsonFields::Naming::CliFlags : JsonFields::Naming::Dotted;
  JsonFields fields(options, where, naming);
  std::unique_ptr<Method> method = m->make(id, fields);
  // Options nobody asked for do not apply to this method: an error, never silently dropped.
  for (auto it = options.begin(); it != options.end(); ++it) {
    if (fields.used().count(it.key())) continue;
    std::string known;
    for (const auto& k : fields.used()) {
      if (m != &info(name) && info(name).fixed.contains(k)) continue;
      known += (known.empty() ? "" : ", ") + (style == OptionStyle::CliFlags ? JsonFields(json::object(), "", naming).field_path(k) : k);
    }
    throw ConfigError(fields.field_path(it.key()) + ": not an option of method " + name +
                      (known.empty() ? " (it takes none)" : " (its options: " + known + ")"));
  }
  return method;
}

}  // namespace phasebench::methods
