// train lista, train fcn, fcn evaluate: the learned methods' training and validation, which need
// LibTorch; their work happens in the plugin libphasebench_torch.so (torch_plugin.cpp), loaded here.
#include <filesystem>

#include "cli_common.h"
#include "phasebench/core/folder_lock.h"
#include "phasebench/core/plugin.h"
#include "torch_plugin.h"

namespace phasebench::cli {
namespace fs = std::filesystem;

namespace {
void torch_command(const std::string& command, const nlohmann::json& args) {
  auto fn = reinterpret_cast<TorchCommandFn>(plugin_symbol(kTorchPlugin, kTorchCommandSymbol));
  nlohmann::json result;
  fn(command, args, result);
  print_json(result);
}
}  // namespace

void register_train(CLI::App& app) {
  auto* train = app.add_subcommand("train", "Train a learned method (lista, fcn)");
  train->require_subcommand(1);
  {
    struct A {
      std::string spec, out, work = "out/train";
    };
    auto a = std::make_shared<A>();
    auto* l = train->add_subcommand("lista", "Train LISTA (Sec. 4.5) from an ISTA start on dataset-builder pairs");
    l->add_option("--spec", a->spec, "Training spec (JSON; configs/lista/*.json)")->required();
    l->add_option("--out", a->out, "Model folder (network.json + arrays, loss.json, loss.svg)")->required();
    l->add_option("--work", a->work, "Folder of the resumable checkpoint")->capture_default_str();
    l->callback([a] { set_action([a] {
      check_output_folder("train lista", "--out", a->out, {"network.json", "loss.json"}, {a->spec});
      check_output_folder("train lista", "--work", a->work, {}, {a->spec});
      torch_command("train lista", {{"spec", a->spec}, {"out", a->out}, {"work", a->work}}); }); });
  }
  {
    struct A {
      std::string spec, out, work = "out/train/fcn";
    };
    auto a = std::make_shared<A>();
    auto* f = train->add_subcommand("fcn", "Train the FCN depth estimator with a jointly learned mask (Ch. 5): classifier, FCN, regression");
    f->add_option("--spec", a->spec, "Training spec (JSON; configs/fcn/*.json)")->required();
    f->add_option("--out", a->out, "Model folder (model.pt, model.json, camera.json, plots, validation)")->required();
    f->add_option("--work", a->work, "Folder of checkpoints and the images set imaged with the learned mask")->capture_default_str();
    f->callback([a] { set_action([a] {
      check_output_folder("train fcn", "--out", a->out, {"model.pt", "model.json", "camera.json"}, {a->spec});
      check_output_folder("train fcn", "--work", a->work, {}, {a->spec});
      torch_command("train fcn", {{"spec", a->spec}, {"out", a->out}, {"work", a->work}}); }); });
  }
  {
    auto* g = app.add_subcommand("fcn", "FCN depth model tools");
    g->require_subcommand(1);
    struct A {
      std::string model, images, out, split = "test", prior = "training";
      int shifts = 1;
    };
    auto a = std::make_shared<A>();
    auto* e = g->add_subcommand("evaluate", "Confusion matrix, top-1/+-1, MAD, MAPE, error vs Psi, textureless, Fig. 52 on an images set");
    e->add_option("--model", a->model, "Model folder (default: models/fcn/learned60-ft-180, kDefaultModel)");
    e->add_option("--images", a->images, "An images set imaged with the model's camera (camera.json)")->required();
    e->add_option("--split", a->split, "Split to score")->capture_default_str();
    e->add_option("--out", a->out, "Report folder")->required();
    e->add_option("--shifts", a->shifts, "1: one pass; 2: shift-and-stitch, four passes at offsets {0, 8} px (stride 8, about 10x the time)")
        ->capture_default_str()
        ->check(CLI::IsMember({1, 2}));
    e->add_option("--prior", a->prior, "training: the Psi prior the model learned from its training frames; flat: divided out (needs the model's class_prior)")
        ->capture_default_str()
        ->check(CLI::IsMember({"training", "flat"}));
    e->callback([a] {
      set_action([a] {
        check_output_folder("fcn evaluate", "--out", a->out, {}, {});
        const FolderLock lock(a->out, "fcn evaluate --out");
        torch_command("fcn evaluate", {{"model", a->model}, {"images", a->images}, {"split", a->split}, {"out", a->out},
                                       {"shifts", a->shifts}, {"prior", a->prior}});
      });
    });
    struct P {
      std::string model, images, split = "train";
    };
    auto pa = std::make_shared<P>();
    auto* p = g->add_subcommand("prior", "Record a model's training Psi prior (its images set's class shares) in its model.json");
    p->add_option("--model", pa->model, "Model folder")->required();
    p->add_option("--images", pa->images, "The images set the model's whole-frame stages trained on")->required();
    p->add_option("--split", pa->split, "Split it trained on")->capture_default_str();
    p->callback([pa] {
      set_action([pa] { torch_command("fcn prior", {{"model", pa->model}, {"images", pa->images}, {"split", pa->split}}); });
    });
  }
}

}  // namespace phasebench::cli
