// Registers fcn (methods/fcn): a trained model from models/fcn/<model> or a folder.
#include "phasebench/methods/fcn/methods.h"

#include "phasebench/core/error.h"
#include "phasebench/core/paths.h"
#include "phasebench/methods/fcn/network.h"

namespace phasebench::fcn {
using namespace methods;
using nlohmann::json;

namespace {
// The method's settings as the leaderboard shows them ("prior" only where it is not the default,
// so entries recorded before the option existed stay the same method).
json settings_json(const std::string& model, Output out, bool flat_prior) {
  json j = {{"model", repo_relative(resolve_model("fcn", model))}, {"output", out == Output::Continuous ? "continuous" : "discrete"}};
  if (flat_prior) j["prior"] = "flat";
  return j;
}

class Fcn : public MethodBase {
 public:
  Fcn(std::string id, const std::string& model, Output out, bool flat_prior)
      : MethodBase(std::move(id), Task::Depth, false, settings_json(model, out, flat_prior)),
        dir_(resolve_model("fcn", model)), out_(out), flat_prior_(flat_prior) {}
  std::string unsuitable(const simulate::CameraConfig& c) const override {
    const std::string why = unsuitable_camera(load(), c);
    return why.empty() ? why : why + "; its camera is " + repo_relative(dir_ / "camera.json");
  }
  std::optional<simulate::CameraConfig> own_camera() const override { return load().camera; }
  void prepare(const simulate::CameraConfig&, const simulate::Optics&) override {
    const DepthModel& m = load();
    if (flat_prior_ && m.class_prior.empty())
      throw UsageError("fcn: \"prior\": \"flat\" needs the model's class_prior; " + repo_relative(dir_ / "model.json") +
                       " has none (record it with `phasebench fcn prior`)");
  }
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
    if (!model_) {
      model_ = std::make_unique<DepthModel>(load_model(dir_));
      model_->flat_prior = flat_prior_;
    }
    return *model_;
  }
  std::filesystem::path dir_;
  Output out_;
  bool flat_prior_ = false;
  mutable std::unique_ptr<DepthModel> model_;
};
}  // namespace

void register_fcn_methods(Registry& r) {
  r.add("fcn", Task::Depth, "FCN depth (Ch. 5) with its jointly learned mask: models/fcn/<model> or a folder",
        [](const std::string& id, JsonFields& o) {
          const std::string out = o.string("output", {"continuous", "discrete"}, "continuous");
          const std::string model = o.string("model", {}, out == "discrete" ? kDefaultDiscreteModel : kDefaultModel);
          // training: the Psi prior learned from the training frames; flat: divided out (label shift).
          const std::string prior = o.string("prior", {"training", "flat"}, "training");
          return std::make_unique<Fcn>(id, model, out == "continuous" ? Output::Continuous : Output::Discrete, prior == "flat");
        });
}

}  // namespace phasebench::fcn
