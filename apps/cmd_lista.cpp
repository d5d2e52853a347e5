// `phasebench train lista --spec SPEC.json --out DIR`: LISTA training (methods/lista). The restore
// side (`restore --method lista-t4|lista-t8|lista`) lives with the other restore methods.
#include <spdlog/spdlog.h>

#include <filesystem>

#include "cli_common.h"
#include "phasebench/core/error.h"
#include "phasebench/methods/lista/train.h"

namespace phasebench::cli {
namespace fs = std::filesystem;

void register_train(CLI::App& app) {
  auto* train = app.add_subcommand("train", "Train a learned method (lista, fcn)");
  train->require_subcommand(1);
  struct A {
    std::string spec, out, work = "out/train";
  };
  auto a = std::make_shared<A>();
  auto* l = train->add_subcommand("lista", "Train LISTA (Sec. 4.5) from an ISTA start on dataset-builder pairs");
  l->add_option("--spec", a->spec, "Training spec (JSON; configs/lista/*.json)")->required();
  l->add_option("--out", a->out, "Model folder (network.json + arrays, loss.json, loss.svg)")->required();
  l->add_option("--work", a->work, "Folder of the resumable checkpoint")->capture_default_str();
  l->callback([a] {
    set_action([a] {
      const lista::ListaTrainSpec spec = lista::load_lista_train_spec(a->spec);
      lista::TrainReport rep;
      const lista::Network net = lista::train_lista(spec, a->out, a->work, &rep);
      print_json({{"out", a->out},
                  {"layers", net.layers()},
                  {"code_size", net.code_size()},
                  {"initial_validation_loss", rep.val_loss.front()},
                  {"final_validation_loss", rep.val_loss.back()},
                  {"train_loss", rep.train_loss},
                  {"val_loss", rep.val_loss},
                  {"steps", rep.steps},
                  {"seconds", rep.seconds}});
    });
  });
}

}  // namespace phasebench::cli
