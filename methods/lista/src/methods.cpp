// Registers lista, lista-t4 and lista-t8 (methods/lista). Inference is Eigen only: no LibTorch.
#include "phasebench/methods/lista/methods.h"

#include "phasebench/core/error.h"
#include "phasebench/core/paths.h"
#include "phasebench/methods/lista/fixed_point.h"
#include "phasebench/methods/lista/restore.h"

namespace phasebench::lista {
using namespace methods;
using nlohmann::json;

namespace {
// The window is listed only when set, so the default's record (and the leaderboards') stays as it was.
json with_window(json j, const RestoreOptions& ro) {
  if (ro.window_sigma_px != RestoreOptions{}.window_sigma_px) j["window_px"] = ro.window_sigma_px;
  return j;
}

// A trained network from models/lista/<model> or a folder, float or fixed point (calibrated on the
// image's own patches, untimed).
class Lista : public MethodBase {
 public:
  Lista(std::string id, std::string model, RestoreOptions ro, bool fixed)
      : MethodBase(std::move(id), Task::Restore, false,
                   with_window(json{{"model", repo_relative(resolve_model("lista", model))}, {"stride", ro.stride}, {"fixed_point", fixed}},
                               ro)),
        dir_(resolve_model("lista", model)), ro_(ro), fixed_(fixed) {}
  json describe() const override {
    json j = MethodBase::describe();
    if (net_) j["layers"] = net_->layers(), j["code_size"] = net_->code_size();
    return j;
  }
  void prepare(const simulate::CameraConfig& c, const simulate::Optics&) override {
    net_ = std::make_unique<Network>(load_network(dir_));
    cfa_ = c.sensor.cfa;
  }
  void prepare_item(const MethodInput& in) override {
    if (fixed_) fixed_net_ = std::make_unique<FixedPointNetwork>(*net_, calibration_patches(in.raw, net_->patch, cfa_));
  }
  MethodOutput run(const MethodInput& in) override {
    RestoreStats st;
    MethodOutput o;
    if (!fixed_) {
      o.rgb = restore_lista(in.raw, *net_, cfa_, ro_, &st);
    } else {
      if (!fixed_net_) prepare_item(in);
      const FixedPointNetwork& q = *fixed_net_;
      o.rgb = restore_lista(in.raw, *net_, cfa_, ro_, &st, [&q](const Eigen::MatrixXf& y) { return q.forward(y); });
      o.stats["fixed_point"] = q.describe();
    }
    o.stats.update({{"model", repo_relative(dir_)}, {"layers", net_->layers()}, {"code_size", net_->code_size()},
                    {"patches", st.patches}, {"seconds", st.seconds}});
    return o;
  }

 private:
  std::filesystem::path dir_;
  RestoreOptions ro_;
  bool fixed_ = false;
  simulate::Cfa cfa_ = simulate::Cfa::RGGB;
  std::unique_ptr<Network> net_;
  std::unique_ptr<FixedPointNetwork> fixed_net_;
};
}  // namespace

void register_lista_methods(Registry& r) {
  r.add("lista", Task::Restore, "LISTA (Sec. 4.5): a trained unrolled-ISTA network, models/lista/<model> or a folder",
        [](const std::string& id, JsonFields& o) {
          const std::string model = o.string("model", {}, "t4-blind");
          RestoreOptions ro;
          ro.stride = o.integer("stride", 2, 8, ro.stride);
          if (ro.stride % 2) config_fail(o.field_path("stride"), "LISTA needs an even stride (patches start on CFA phase 0)");
          ro.window_sigma_px = o.number("window_px", 0, 64, ro.window_sigma_px);
          const bool fixed = o.boolean("fixed_point", false);
          return std::make_unique<Lista>(id, model, ro, fixed);
        });
  r.add_preset("lista-t4", "lista", {{"model", "t4-blind"}}, "LISTA T = 4, the shipped blind model (Psi 0...8)");
  r.add_preset("lista-t8", "lista", {{"model", "t8-blind"}}, "LISTA T = 8, the shipped blind model (Psi 0...8)");
}

}  // namespace phasebench::lista
