// sparse train: the K-SVD dictionary of the sparse methods (methods/sparse); the methods themselves
// run through `restore` / `depth` (cmd_methods.cpp).
#include <spdlog/spdlog.h>

#include <filesystem>

#include "cli_common.h"
#include "phasebench/core/folder_lock.h"
#include "phasebench/core/error.h"
#include "phasebench/methods/sparse/dictionary.h"
#include "phasebench/simulate/dataset.h"

namespace phasebench::cli {
namespace fs = std::filesystem;

void register_sparse(CLI::App& app) {
  {  // sparse train
    struct A {
      std::vector<std::string> images{"shared:natural"};
      std::string out;
      int samples = 40000, trained_atoms = 256, atoms = 192, iterations = 10, sparsity = 6, patch = 8;
      bool exact = false;
      std::string photo_encoding = "srgb";
    };
    auto a = std::make_shared<A>();
    auto* s = app.add_subcommand("sparse", "Sparse-coding models (K-SVD dictionaries)");
    s->require_subcommand(1);
    auto* t = s->add_subcommand("train", "Train the sharp RGB patch dictionary by K-SVD on natural images");
    t->add_option("--images", a->images, "Image folders or files (\"shared:natural\" is ../shared/data/natural)")
        ->capture_default_str();
    t->add_option("--out", a->out, "Output folder (dictionary.npy + dictionary.json)")->required();
    t->add_option("--samples", a->samples, "Training patches")->capture_default_str()->check(CLI::Range(1, 10000000));
    t->add_option("--trained-atoms", a->trained_atoms, "K-SVD atoms before the low-frequency selection")
        ->capture_default_str()->check(CLI::Range(1, 4096));
    t->add_option("--atoms", a->atoms, "Atoms kept (lowest spectral spread)")->capture_default_str()->check(CLI::Range(1, 4096));
    t->add_option("--iterations", a->iterations, "K-SVD iterations")->capture_default_str()->check(CLI::Range(0, 1000));
    t->add_option("--sparsity", a->sparsity, "Atoms per training patch")->capture_default_str()->check(CLI::Range(1, 192));
    t->add_option("--patch", a->patch, "Patch side in pixels")
        ->capture_default_str()->check(CLI::Range(4, 32));
    t->add_flag("--exact", a->exact, "Exact (SVD) atom update instead of the approximate one");
    t->add_option("--photo-encoding", a->photo_encoding,
                  "srgb: photographs decoded to linear light; values: their stored values taken as intensities (for value-space sets)")
        ->capture_default_str()->check(CLI::IsMember({"srgb", "values"}));
    t->callback([a] {
      set_action([a] {
        std::vector<fs::path> files;
        for (const auto& src : a->images)
          for (const auto& f : simulate::list_images(simulate::resolve_source(src))) files.push_back(f);
        if (files.empty()) throw UsageError("sparse train --images: no PNG, JPEG or EXR image found");
        // Kodak is the restoration benchmark's evaluation set: a dictionary trained on it has seen the test.
        for (const auto& f : files)
          if (simulate::is_evaluation_only(f))
            throw UsageError("sparse train --images: " + f.string() + " is a Kodak image; Kodak is for evaluation only (train on shared:natural)");
        if (a->atoms > a->trained_atoms)
          throw UsageError("sparse train --atoms " + std::to_string(a->atoms) + ": more than --trained-atoms " + std::to_string(a->trained_atoms));
        std::vector<fs::path> inputs(files.begin(), files.end());
        check_output_folder("sparse train", "--out", a->out, {"dictionary.npy", "dictionary.json"}, inputs);
        const FolderLock lock(a->out, "sparse train --out");
        sparse::DictionaryTrainingOptions o;
        o.patch = a->patch;
        o.samples = a->samples;
        o.trained_atoms = a->trained_atoms;
        o.atoms = a->atoms;
        o.ksvd.iterations = a->iterations;
        o.ksvd.sparsity = a->sparsity;
        o.ksvd.exact_update = a->exact;
        o.seed = o.ksvd.seed = globals().seed;
        o.photo_values = a->photo_encoding == "values";
        spdlog::info("K-SVD on {} patches from {} images: {} atoms, {} iterations, sparsity {}", o.samples, files.size(),
                     o.trained_atoms, o.ksvd.iterations, o.ksvd.sparsity);
        sparse::KsvdReport rep;
        sparse::Dictionary d = sparse::train_dictionary(files, o, &rep);
        std::string cmd = "phasebench --seed " + std::to_string(globals().seed) + " sparse train --out " + a->out;
        for (const auto& src : a->images) cmd += " --images " + src;
        cmd += " --samples " + std::to_string(a->samples) + " --trained-atoms " + std::to_string(a->trained_atoms) +
               " --atoms " + std::to_string(a->atoms) + " --iterations " + std::to_string(a->iterations) + " --sparsity " +
               std::to_string(a->sparsity) + (a->exact ? " --exact" : "") +
               (o.photo_values ? " --photo-encoding values" : "") + (a->patch != 8 ? " --patch " + std::to_string(a->patch) : "");
        d.provenance["command"] = cmd;
        d.provenance["image_sources"] = a->images;
        sparse::save_dictionary(d, a->out);
        print_json({{"out", a->out}, {"rmse_per_iteration", rep.rmse}, {"replaced", rep.replaced}, {"seconds", rep.seconds}});
      });
    });
  }
}

}  // namespace phasebench::cli
