// The sparse methods (methods/sparse): `sparse train` (K-SVD dictionary), `restore --method omp|omp-psi`
// (blind / Psi-told EDOF from a raw mosaic) and `depth --method sparse` (depth by dictionary scoring).
#include <spdlog/spdlog.h>

#include <cmath>
#include <filesystem>
#include <sstream>

#include "cli_common.h"
#include "phasebench/core/error.h"
#include "phasebench/core/image_io.h"
#include "phasebench/methods/sparse/depth.h"
#include "phasebench/methods/lista/fixed_point.h"
#include "phasebench/methods/lista/restore.h"
#include "phasebench/methods/sparse/edof.h"
#include "phasebench/reports/panels.h"
#include "phasebench/simulate/dataset.h"

namespace phasebench::cli {
namespace fs = std::filesystem;

std::vector<double> parse_psi_list(const std::string& s, const std::string& opt) {
  std::vector<double> v;
  auto bad = [&] { return UsageError(opt + ": expected A:B:STEP or a comma list like 0,4,8, got \"" + s + "\""); };
  if (s.find(':') != std::string::npos) {
    double a, b, step;
    char c1, c2;
    std::istringstream in(s);
    if (!(in >> a >> c1 >> b >> c2 >> step) || c1 != ':' || c2 != ':' || step <= 0 || b < a) throw bad();
    for (int k = 0; a + k * step <= b + 1e-9; ++k) v.push_back(std::round((a + k * step) * 1e9) / 1e9);
  } else {
    std::istringstream in(s);
    std::string tok;
    while (std::getline(in, tok, ',')) {
      try {
        std::size_t used = 0;
        v.push_back(std::stod(tok, &used));
        if (used != tok.size()) throw bad();
      } catch (const std::invalid_argument&) {
        throw bad();
      }
    }
  }
  if (v.empty()) throw bad();
  return v;
}

namespace {
Image read_raw(const std::string& path) {
  const Image raw = read_image(path);
  if (raw.channels != 1)
    throw UsageError("--raw " + path + ": expected a one-channel Bayer mosaic (raw.png from `phasebench simulate`), got " +
                     std::to_string(raw.channels) + " channels");
  return raw;
}

void write_rgb(const fs::path& out, const Image& linear) {
  const std::string ext = out.extension().string();
  if (ext == ".exr")
    write_image(out, linear);
  else
    write_image(out, linear_to_srgb(linear));
}

void restore_with_lista(const std::string& method, const std::string& model, bool fixed_point,
                        const simulate::CameraConfig& cfg, const Image& raw, int stride, const std::string& out) {
  fs::path dir = model;
  if (dir.empty()) {
    if (method == "lista") throw UsageError("restore --method lista: give --model");
    dir = lista::default_models_dir() / (method.substr(6) + "-blind");
  }
  const lista::Network net = lista::load_network(dir);
  lista::RestoreOptions ro;
  ro.stride = stride;
  lista::RestoreStats st;
  Image rgb;
  nlohmann::json fp;
  if (fixed_point) {
    const lista::FixedPointNetwork q(net, lista::calibration_patches(raw, net.patch, cfg.sensor.cfa));
    rgb = lista::restore_lista(raw, net, cfg.sensor.cfa, ro, &st, [&](const Eigen::MatrixXf& y) { return q.forward(y); });
    fp = q.describe();
  } else {
    rgb = lista::restore_lista(raw, net, cfg.sensor.cfa, ro, &st);
  }
  write_rgb(out, rgb);
  print_json({{"out", out}, {"method", method}, {"model", dir.string()}, {"layers", net.layers()}, {"code_size", net.code_size()},
              {"patches", st.patches}, {"seconds", st.seconds}, {"fixed_point", fp}});
}
}  // namespace

void register_sparse(CLI::App& app) {
  {  // sparse train
    struct A {
      std::vector<std::string> images{"shared:natural"};
      std::string out;
      int samples = 40000, trained_atoms = 256, atoms = 192, iterations = 10, sparsity = 6;
      bool exact = false;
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
    t->add_flag("--exact", a->exact, "Exact (SVD) atom update instead of the approximate one");
    t->callback([a] {
      set_action([a] {
        std::vector<fs::path> files;
        for (const auto& src : a->images)
          for (const auto& f : simulate::list_images(simulate::resolve_source(src))) files.push_back(f);
        sparse::DictionaryTrainingOptions o;
        o.samples = a->samples;
        o.trained_atoms = a->trained_atoms;
        o.atoms = a->atoms;
        o.ksvd.iterations = a->iterations;
        o.ksvd.sparsity = a->sparsity;
        o.ksvd.exact_update = a->exact;
        o.seed = o.ksvd.seed = globals().seed;
        spdlog::info("K-SVD on {} patches from {} images: {} atoms, {} iterations, sparsity {}", o.samples, files.size(),
                     o.trained_atoms, o.ksvd.iterations, o.ksvd.sparsity);
        sparse::KsvdReport rep;
        sparse::Dictionary d = sparse::train_dictionary(files, o, &rep);
        std::string cmd = "phasebench --seed " + std::to_string(globals().seed) + " sparse train --out " + a->out;
        for (const auto& src : a->images) cmd += " --images " + src;
        cmd += " --samples " + std::to_string(a->samples) + " --trained-atoms " + std::to_string(a->trained_atoms) +
               " --atoms " + std::to_string(a->atoms) + " --iterations " + std::to_string(a->iterations) + " --sparsity " +
               std::to_string(a->sparsity) + (a->exact ? " --exact" : "");
        d.provenance["command"] = cmd;
        d.provenance["image_sources"] = a->images;
        sparse::save_dictionary(d, a->out);
        print_json({{"out", a->out}, {"rmse_per_iteration", rep.rmse}, {"replaced", rep.replaced}, {"seconds", rep.seconds}});
      });
    });
  }
  {  // restore
    struct A {
      std::string method = "omp", camera = "thesis-kowa", raw, out, dictionary, psis = "0,4,8", atom_blur = "context", model;
      bool fixed_point = false;
      std::optional<double> psi;
      int stride = 2, max_atoms = 8;
      std::optional<double> noise_dn;
    };
    auto a = std::make_shared<A>();
    auto* r = app.add_subcommand("restore", "All-in-focus RGB from a raw mosaic (extended depth of field)");
    r->add_option("--method", a->method,
                  "omp (blind, multi-focus dictionary), omp-psi (told --psi), lista-t4 | lista-t8 (the shipped blind LISTA "
                  "models) or lista (--model)")
        ->capture_default_str()->check(CLI::IsMember({"omp", "omp-psi", "lista-t4", "lista-t8", "lista"}));
    r->add_option("--model", a->model, "LISTA model folder (default for lista-tT: models/lista/tT-blind)");
    r->add_flag("--fixed-point", a->fixed_point, "LISTA in the FPGA's 16-bit / 48-bit arithmetic (Sec. 4.5.2)");
    r->add_option("--camera", a->camera, "Camera preset or file (PSFs and CFA)")->capture_default_str();
    r->add_option("--raw", a->raw, "Raw mosaic (raw.png from simulate)")->required();
    r->add_option("--out", a->out, "Output image: .png (sRGB) or .exr (linear)")->required();
    r->add_option("--dictionary", a->dictionary, "Dictionary folder (default: models/sparse/natural-192)");
    r->add_option("--psis", a->psis, "Psi values of the multi-focus dictionary (blind)")->capture_default_str();
    r->add_option("--psi", a->psi, "The scene's Psi (omp-psi)");
    r->add_option("--atom-blur", a->atom_blur, "context (learned from the dictionary's training images) or zero")
        ->capture_default_str()->check(CLI::IsMember({"context", "zero"}));
    r->add_option("--stride", a->stride, "Patch stride (1: full overlap)")->capture_default_str()->check(CLI::Range(1, 8));
    r->add_option("--max-atoms", a->max_atoms, "Sparsity limit per patch")->capture_default_str()->check(CLI::Range(1, 64));
    r->add_option("--noise-dn", a->noise_dn, "AWGN sigma of the raw in 8-bit DN (default: the camera's)");
    r->callback([a] {
      set_action([a] {
        const simulate::CameraConfig cfg = simulate::load_camera(a->camera);
        if (a->method.rfind("lista", 0) == 0) {
          restore_with_lista(a->method, a->model, a->fixed_point, cfg, read_raw(a->raw), a->stride, a->out);
          return;
        }
        if (!a->model.empty() || a->fixed_point) throw UsageError("restore: --model and --fixed-point are for the lista methods");
        const simulate::Optics optics(cfg);
        const fs::path dict_dir = a->dictionary.empty() ? sparse::default_dictionary_dir() : fs::path(a->dictionary);
        const sparse::Dictionary sharp = sparse::load_dictionary(dict_dir);
        sparse::MultiFocusOptions mo;
        if (a->method == "omp-psi") {
          if (!a->psi) throw UsageError("restore --method omp-psi: give --psi");
          mo.psis = {*a->psi};
        } else {
          if (a->psi) throw UsageError("restore --method omp is blind: --psi is only for omp-psi");
          mo.psis = parse_psi_list(a->psis, "--psis");
        }
        const Image raw = read_raw(a->raw);
        if (a->atom_blur == "context") mo.context = sparse::context_from_dictionary(sharp);
        const sparse::MultiFocusDictionary dict(sharp, optics, mo);
        sparse::EdofOptions eo;
        eo.stride = a->stride;
        eo.max_atoms = a->max_atoms;
        eo.noise_sigma_dn = a->noise_dn ? *a->noise_dn : cfg.sensor.noise.awgn_sigma_dn;
        sparse::EdofStats st;
        const Image out = sparse::restore_edof(raw, dict, eo, &st);
        write_rgb(a->out, out);
        print_json({{"out", a->out}, {"method", a->method}, {"psis", mo.psis}, {"patches", st.patches},
                    {"mean_atoms", st.mean_atoms}, {"sub_usage", st.sub_usage}, {"dropped_atoms", dict.dropped_atoms()},
                    {"seconds", st.seconds}});
      });
    });
  }
  {  // depth
    struct A {
      std::string method = "sparse", camera = "thesis-kowa", raw, out, dictionary, psis = "-4:10:1", atom_blur = "context", model;
      int stride = 4, max_atoms = 32;
      double smooth = 8, min_texture = 10;
      std::optional<double> noise_dn;
    };
    auto a = std::make_shared<A>();
    auto* d = app.add_subcommand("depth", "Psi and depth maps from a raw mosaic");
    d->add_option("--method", a->method,
                  "sparse (dictionary scoring, Sec. 4.6), fcn (continuous Psi, Sec. 5.4.3) or fcn-discrete (15 classes, Sec. 5.4.2)")
        ->capture_default_str()
        ->check(CLI::IsMember({"sparse", "fcn", "fcn-discrete"}));
    d->add_option("--model", a->model, "FCN model folder (default: models/fcn/default)");
    d->add_option("--camera", a->camera, "Camera preset or file")->capture_default_str();
    d->add_option("--raw", a->raw, "Raw mosaic (raw.png from simulate)")->required();
    d->add_option("--out", a->out, "Psi map (.exr, channel Psi); NAME_colour.png, NAME_confidence.exr, NAME_depth.exr beside it")
        ->required();
    d->add_option("--dictionary", a->dictionary, "Dictionary folder (default: models/sparse/natural-192)");
    d->add_option("--psis", a->psis, "Candidate Psi values")->capture_default_str();
    d->add_option("--atom-blur", a->atom_blur, "context (learned from the dictionary's training images) or zero")
        ->capture_default_str()->check(CLI::IsMember({"context", "zero"}));
    d->add_option("--stride", a->stride, "Patch stride")->capture_default_str()->check(CLI::Range(1, 8));
    d->add_option("--max-atoms", a->max_atoms, "Atom limit of the error-limited pursuit")->capture_default_str();
    d->add_option("--smooth-px", a->smooth, "Gaussian sigma of the vote maps")->capture_default_str();
    d->add_option("--min-texture", a->min_texture, "Patches with less AC energy than this x the error target do not vote")
        ->capture_default_str();
    d->add_option("--noise-dn", a->noise_dn, "AWGN sigma of the raw in 8-bit DN (default: the camera's)");
    d->callback([a, d] {
      const bool camera_given = d->get_option("--camera")->count() > 0;
      set_action([a, camera_given] {
        const fs::path out(a->out);
        if (out.extension() != ".exr") throw UsageError("--out: the Psi map is written as .exr");
        if (a->method != "sparse") {
          depth_with_fcn(a->method, a->model, camera_given ? a->camera : std::string(), read_raw(a->raw), out);
          return;
        }
        const simulate::CameraConfig cfg = simulate::load_camera(a->camera);
        const simulate::Optics optics(cfg);
        const fs::path dict_dir = a->dictionary.empty() ? sparse::default_dictionary_dir() : fs::path(a->dictionary);
        sparse::MultiFocusOptions mo;
        mo.psis = parse_psi_list(a->psis, "--psis");
        const Image raw = read_raw(a->raw);
        const sparse::Dictionary sharp = sparse::load_dictionary(dict_dir);
        if (a->atom_blur == "context") mo.context = sparse::context_from_dictionary(sharp);
        const sparse::MultiFocusDictionary dict(sharp, optics, mo);
        sparse::SparseDepthOptions so;
        so.stride = a->stride;
        so.max_atoms = a->max_atoms;
        so.smooth_sigma_px = a->smooth;
        so.min_texture = a->min_texture;
        so.noise_sigma_dn = a->noise_dn ? *a->noise_dn : cfg.sensor.noise.awgn_sigma_dn;
        const sparse::SparseDepth r = sparse::estimate_sparse_depth(raw, dict, so);
        write_image(out, r.psi);
        const fs::path stem = out.parent_path() / out.stem();
        write_image(stem.string() + "_colour.png", reports::false_colour(r.psi, cfg.psi_min, cfg.psi_max, 12));
        write_image(stem.string() + "_confidence.exr", r.confidence);
        Image z(r.psi.width, r.psi.height, {"Z"});
        for (std::size_t i = 0; i < z.data.size(); ++i) z.data[i] = static_cast<float>(optics.depth_from_psi(r.psi.data[i]));
        write_image(stem.string() + "_depth.exr", z);  // Eq. 68
        print_json({{"out", a->out}, {"psis", mo.psis}, {"filled_fraction", r.filled_fraction}, {"seconds", r.seconds}});
      });
    });
  }
}

}  // namespace phasebench::cli
