// dataset build / verify: training and evaluation sets with SHA-256 manifests (simulate/dataset.h).
#include <spdlog/spdlog.h>

#include "cli_common.h"
#include "phasebench/core/error.h"
#include "phasebench/simulate/dataset.h"

namespace phasebench::cli {

void register_dataset(CLI::App& app) {
  auto* d = app.add_subcommand("dataset", "Build or verify a training / evaluation set (patches, images, uniform, planes, hard)");
  d->require_subcommand(1);
  {
    struct A {
      std::string spec, out;
    };
    auto a = std::make_shared<A>();
    auto* b = d->add_subcommand("build", "Build a set from a spec; resumes after a kill, skips finished items");
    b->add_option("--spec", a->spec, "Dataset spec (JSON; see configs/datasets/)")->required();
    b->add_option("--out", a->out, "Output folder")->required();
    b->callback([a] {
      set_action([a] {
        if (globals().seed_given)
          throw UsageError("dataset build: --seed has no effect here; the set's seed is the spec's \"seed\" field (" + a->spec + ")");
        const auto spec = simulate::load_dataset_spec(a->spec);
        check_output_folder("dataset build", "--out", a->out, {"manifest.json", "spec.json"}, {a->spec});
        const auto rep = simulate::build_dataset(spec, a->out);
        spdlog::info("{}: {} items ({} built, {} already there), {} files, {:.1f} MB in {:.1f} s", a->out, rep.items,
                     rep.built, rep.skipped, rep.files, double(rep.bytes) / 1e6, rep.seconds);
        print_json({{"out", a->out}, {"kind", spec.kind}, {"items", rep.items}, {"built", rep.built},
                    {"skipped", rep.skipped}, {"files", rep.files}, {"bytes", rep.bytes}, {"seconds", rep.seconds}});
      });
    });
  }
  {
    auto dir = std::make_shared<std::string>();
    auto* v = d->add_subcommand("verify", "Check every file of a built set against its manifest (presence, size, SHA-256)");
    v->add_option("dir", *dir, "Dataset folder")->required();
    v->callback([dir] {
      set_action([dir] {
        const auto rep = simulate::verify_dataset(*dir);
        print_json({{"dir", *dir}, {"files_checked", rep.files_checked}, {"problems", rep.problems}, {"ok", rep.problems.empty()}});
        if (!rep.problems.empty())
          throw Error(std::to_string(rep.problems.size()) + " problem(s) in " + *dir + ", first: " + rep.problems.front());
      });
    });
  }
}

}  // namespace phasebench::cli
