#pragma once
// The interface of libphasebench_torch.so (apps/torch_plugin.cpp), loaded with plugin_symbol().
#include <nlohmann/json.hpp>
#include <string>

namespace phasebench::cli {
constexpr const char* kTorchPlugin = "phasebench_torch";
constexpr const char* kTorchCommandSymbol = "phasebench_torch_command";
// command: "train lista" {spec, out, work}, "train fcn" {spec, out, work}, "fcn evaluate" {model,
// images, split, out}; `result` is what the command prints.
using TorchCommandFn = void (*)(const std::string& command, const nlohmann::json& args, nlohmann::json& result);
}  // namespace phasebench::cli
