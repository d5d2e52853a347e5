// libphasebench_torch.so: everything of the CLI that needs LibTorch, loaded on first use (loading
// LibTorch costs 0.6 s, which commands that never train or run a network should not pay).
//   phasebench_register_methods  the FCN methods (the registry calls it when an fcn method is made)
//   phasebench_torch_command     train lista, train fcn, fcn evaluate (cmd_train.cpp calls it)
#include <memory>
#include <string>
#include <utility>

#include "phasebench/core/error.h"
#include "phasebench/core/folder_lock.h"
#include "phasebench/core/json_fields.h"
#include "phasebench/core/sha256.h"
#include "phasebench/methods/fcn/evaluate.h"
#include "phasebench/methods/fcn/methods.h"
#include "phasebench/methods/fcn/train.h"
#include "phasebench/methods/lista/train.h"
#include "torch_plugin.h"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace phasebench;

extern "C" void phasebench_register_methods(methods::Registry& r) { fcn::register_fcn_methods(r); }

namespace {
// One training per model folder and per checkpoint: two runs of one spec would overwrite each
// other's checkpoints and model files. --work itself stays shared (every spec's checkpoints and the
// FCN's images sets, which dataset builds lock on their own), so the lock is on the spec's name in it.
std::pair<std::unique_ptr<FolderLock>, std::unique_ptr<FolderLock>> lock_training(const std::string& what, const json& a,
                                                                                  const std::string& name) {
  auto out = std::make_unique<FolderLock>(a.at("out").get<std::string>(), what + " --out");
  auto work = FolderLock::member(a.at("work").get<std::string>(), name, what + " --work", FolderLock::IfBusy::refuse);
  return {std::move(out), std::move(work)};
}
}  // namespace

extern "C" void phasebench_torch_command(const std::string& command, const json& a, json& result) {
  if (command == "train lista") {
    const lista::ListaTrainSpec spec = lista::load_lista_train_spec(a.at("spec").get<std::string>());
    const auto locks = lock_training("train lista", a, spec.name);
    lista::TrainReport rep;
    const lista::Network net = lista::train_lista(spec, a.at("out").get<std::string>(), a.at("work").get<std::string>(), &rep);
    result = {{"out", a.at("out")},
              {"layers", net.layers()},
              {"code_size", net.code_size()},
              {"initial_validation_loss", rep.val_loss.front()},
              {"final_validation_loss", rep.val_loss.back()},
              {"train_loss", rep.train_loss},
              {"val_loss", rep.val_loss},
              {"steps", rep.steps},
              {"seconds", rep.seconds}};
  } else if (command == "train fcn") {
    const fcn::FcnTrainSpec spec = fcn::load_fcn_train_spec(a.at("spec").get<std::string>());
    const auto locks = lock_training("train fcn", a, spec.name);
    const fcn::DepthModel m = fcn::train_fcn(spec, a.at("out").get<std::string>(), fs::path(a.at("work").get<std::string>()) / spec.name,
                                              fs::path(a.at("work").get<std::string>()) / "images");
    result = {{"out", a.at("out")}, {"training", m.provenance}};
  } else if (command == "fcn evaluate") {
    const std::string model = a.at("model").get<std::string>();
    fcn::DepthModel m = fcn::load_model(model.empty() ? fcn::default_model_dir() : fs::path(model));
    m.flat_prior = a.value("prior", std::string("training")) == "flat";
    const fcn::FcnEvaluation ev = fcn::evaluate_fcn(m, a.at("images").get<std::string>(), a.at("split").get<std::string>(), a.value("shifts", 1));
    fcn::write_evaluation(ev, m.camera, a.at("out").get<std::string>(), m.continuous ? "FCN (continuous)" : "FCN (discrete)");
    result = ev.to_json();
  } else if (command == "fcn prior") {
    const fs::path dir = a.at("model").get<std::string>(), images = a.at("images").get<std::string>();
    const std::string split = a.at("split").get<std::string>();
    // It rewrites the model's model.json: not while a training or another prior writes that folder.
    const FolderLock lock(dir, "fcn prior --model");
    const fcn::DepthModel m = fcn::load_model(dir);
    // The set must be one the model could have trained on: imaged through its optics.
    const nlohmann::json manifest = load_json_file((images / "manifest.json").string());
    if (!manifest.contains("camera")) throw UsageError("fcn prior --images: " + images.string() + " is not an images set (its manifest names no camera)");
    const std::string why = fcn::unsuitable_camera(m, simulate::CameraConfig::from_json(manifest.at("camera")));
    if (!why.empty()) throw UsageError("fcn prior --images: " + images.string() + " was imaged through another camera: " + why);
    const std::vector<double> prior = fcn::class_prior_of_set(images, split, m.net->spec().class_psi);
    fcn::record_class_prior(dir, prior, {{"images_set", images.string()}, {"split", split},
                                         {"manifest_sha256", sha256_file(images / "manifest.json")}});
    result = {{"model", dir.string()}, {"class_prior", prior}};
  } else {
    throw Error("libphasebench_torch: unknown command " + command);
  }
}
