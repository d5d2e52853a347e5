// Registers fcn (methods/fcn): a trained model from models/fcn/<model> or a folder.
#include "phasebench/methods/fcn/methods.h"

#include "phasebench/core/paths.h"
#include "phasebench/methods/fcn/network.h"

namespace phasebench::fcn {
using namespace methods;
using nlohmann::json;

namespace {
class Fcn : public MethodBase {
 public:
  Fcn(std::string id, const std::string& model, Output out)
      : MethodBase(std::move(id), Task::Depth, false,
                   json{{"model", repo_relative(resolve_model("fcn", model))}, {"output", out == Output::Continuous ? "continuous" : "discrete"}}),
        dir_(resolve_model("fcn", model)), out_(out) {}
  std::string unsuitable(const simulate::CameraConfig& c) const override {
    const std::string why = unsuitable_camera(load(), c);
    return why.empty() ? why : why + "; its camera is " + repo_relative(dir_ / "camera.json");
  }
  std::optional<simulate::CameraConfig> own_camera() const override { return load().camera; }
  void prepare(const simulate::CameraConfig&, const simulate::Optics&) override { load(); }
  MethodOutput run(const MethodInput& in) override {
    const DepthEstimate e = estimate_depth(load(), in.raw, out_);
    MethodOutput o;
    o.psi = e.psi;
    o.confidence = e.confidence;
    o.stats = {{"model", repo_relative(dir_)}, {"camera", model_->camera.name}, {"seconds", e.seconds}};
    return o;
  }

 private:
  DepthModel& load() const {
    if (!model_) model_ = std::make_unique<DepthModel>(load_model(dir_));
    return *model_;
  }
  std::filesystem::path dir_;
  Output out_;
  mutable std::unique_ptr<DepthModel> model_;
};
}  // namespace

void register_fcn_methods(Registry& r) {
  r.add("fcn", Task::Depth, "FCN depth (Ch. 5) with its jointly learned mask: models/fcn/<model> or a folder",
        [](const std::string& id, JsonFields& o) {
          const std::string model = o.string("model", {}, kDefaultModel);
          const std::string out = o.string("output", {"continuous", "discrete"}, "continuous");
          return std::make_unique<Fcn>(id, model, out == "continuous" ? Output::Continuous : Output::Discrete);
        });
}

}  // namespace phasebench::fcn
