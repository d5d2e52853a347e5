// Every built-in method, registered once: the CLI's restore/depth and the leaderboard harness both
// make methods from this registry. A new method family adds one line here (see registry.h).
#include "phasebench/methods/baseline/methods.h"
#include "phasebench/methods/external/methods.h"
#include "phasebench/methods/lista/methods.h"
#include "phasebench/methods/registry.h"
#include "phasebench/methods/sparse/methods.h"

namespace phasebench::methods {

Registry& registry() {
  static Registry* r = [] {
    auto* reg = new Registry;
    baseline::register_baseline_methods(*reg);
    sparse::register_sparse_methods(*reg);
    lista::register_lista_methods(*reg);
    external::register_external_methods(*reg);
    // LibTorch methods: registered by the plugin when first made (methods/fcn/src/methods.cpp).
    reg->add_plugin_method("fcn", Task::Depth, "FCN depth (Ch. 5) with its jointly learned mask: models/fcn/<model> or a folder",
                           "phasebench_torch");
    reg->add_preset("fcn-discrete", "fcn", {{"output", "discrete"}}, "FCN depth, the 15-class output (Sec. 5.4.2)");
    return reg;
  }();
  return *r;
}

std::unique_ptr<Method> make_method(const nlohmann::json& spec, const std::string& where, OptionStyle style) {
  return registry().make(spec, where, style);
}

}  // namespace phasebench::methods
