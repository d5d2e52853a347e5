// restore and depth: any registered method on one raw mosaic (methods/registry.h). The options a
// method takes are passed on as given; options the chosen method does not take are refused.
#include <spdlog/spdlog.h>

#include <chrono>
#include <filesystem>
#include <optional>

#include "cli_common.h"
#include "phasebench/core/error.h"
#include "phasebench/core/image_io.h"
#include "phasebench/methods/registry.h"
#include "phasebench/reports/panels.h"
#include "phasebench/simulate/psi_map.h"

namespace phasebench::cli {
namespace fs = std::filesystem;
using methods::Task;

namespace {
// The method options of the CLI, by their registry name; only those given reach the method.
struct MethodOptions {
  std::optional<std::string> model, dictionary, psis, atom_blur, descriptor, output, prior, dc;
  std::optional<int> stride, max_atoms, dc_iterations;
  std::optional<double> smooth_px, min_texture, psi;
  bool fixed_point = false;
  nlohmann::json spec(const std::string& method, bool psi_is_option) const {
    nlohmann::json j = {{"method", method}};
    auto put = [&](const char* k, const auto& v) {
      if (v) j[k] = *v;
    };
    put("model", model), put("dictionary", dictionary), put("psis", psis), put("atom_blur", atom_blur);
    put("descriptor", descriptor), put("output", output), put("prior", prior), put("stride", stride), put("max_atoms", max_atoms);
    put("smooth_px", smooth_px), put("min_texture", min_texture), put("dc", dc), put("dc_iterations", dc_iterations);
    if (psi_is_option) put("psi", psi);
    if (fixed_point) j["fixed_point"] = true;
    return j;
  }
};

struct Args {
  std::string method, camera = "thesis-kowa", raw, out, psi_map;
  bool camera_given = false;
  std::optional<double> noise_dn;
  MethodOptions opt;
};

std::string method_list(Task t) {
  std::string s;
  for (const auto* m : methods::registry().list(t)) s += "\n  " + m->name + ": " + m->summary;
  return s;
}

Image read_raw(const std::string& path) {
  const Image raw = read_image(path);
  if (raw.channels != 1)
    throw UsageError("--raw " + path + ": expected a one-channel Bayer mosaic (raw.png from `phasebench simulate`), got " +
                     std::to_string(raw.channels) + " channels");
  return raw;
}

void add_method_options(CLI::App* c, MethodOptions& o, Task task) {
  c->add_option("--model", o.model, "Model name (models/<family>/NAME) or folder (lista, fcn)");
  c->add_option("--dictionary", o.dictionary, "Sparse dictionary folder (default: models/sparse/natural-192)");
  c->add_option("--psis", o.psis, "Psi values of the multi-focus dictionary: A:B:STEP or a,b,c");
  c->add_option("--atom-blur", o.atom_blur, "context (learned from the dictionary's training images) or zero");
  c->add_option("--stride", o.stride, "Patch stride");
  c->add_option("--max-atoms", o.max_atoms, "Sparsity limit per patch");
  c->add_option("--descriptor", o.descriptor, "External method descriptor (JSON)");
  if (task == Task::Restore) {
    c->add_flag("--fixed-point", o.fixed_point, "LISTA in the FPGA's 16-bit / 48-bit arithmetic (Sec. 4.5.2)");
    c->add_option("--dc", o.dc, "OMP patch DC: raw (the raw patch's per-colour mean) or predicted (less the DC its atoms' blur brings)");
    c->add_option("--dc-iterations", o.dc_iterations, "OMP: DC back-projection steps after the pursuit (0: none)");
  } else {
    c->add_option("--output", o.output, "FCN output: continuous (default model learned60-ft-180) or discrete (default model learned60-cls-180)");
    c->add_option("--prior", o.prior, "FCN Psi prior: training (learned from its training frames) or flat (divided out)");
    c->add_option("--smooth-px", o.smooth_px, "Sparse depth: Gaussian sigma of the vote maps");
    c->add_option("--min-texture", o.min_texture, "Sparse depth: patches with less AC energy than this x the error target do not vote");
  }
}

// Makes the method, chooses the camera, runs it once; what both commands share.
methods::MethodOutput run_one(const Args& a, Task task, const char* command, std::unique_ptr<methods::Method>& m,
                              simulate::CameraConfig& cfg) {
  m = methods::make_method(a.opt.spec(a.method, task == Task::Depth), command, methods::OptionStyle::CliFlags);
  if (m->task() != task)
    throw UsageError(std::string(command) + " --method " + a.method + ": a " + to_string(m->task()) + " method (use `phasebench " +
                     to_string(m->task()) + "`)");
  if (m->oracle())
    throw UsageError(std::string(command) + " --method " + a.method + ": an oracle (it reads the ground truth); score it with `phasebench bench`");
  const auto own = m->own_camera();
  cfg = a.camera_given || !own ? simulate::load_camera(a.camera) : *own;
  if (const std::string why = m->unsuitable(cfg); !why.empty())
    throw UsageError(std::string(command) + " --method " + a.method + " --camera " + cfg.name + ": " + why +
                     (a.camera_given ? "; image the raw with that camera, or leave --camera out" : ""));
  if (a.noise_dn) cfg.sensor.noise.awgn_sigma_dn = check_number(std::string(command) + " --noise-dn", *a.noise_dn, 0, 255);
  auto t0 = std::chrono::steady_clock::now();
  auto lap = [&t0](const char* what) {
    const auto t = std::chrono::steady_clock::now();
    spdlog::debug("{}: {:.3f} s", what, std::chrono::duration<double>(t - t0).count());
    t0 = t;
  };
  lap("method made");
  const Image raw = read_raw(a.raw);
  lap("raw read");
  Image told;
  if (task == Task::Restore) {
    if (m->told_psi() && !a.opt.psi && a.psi_map.empty())
      throw UsageError(std::string(command) + " --method " + a.method + " is told the scene's Psi: give --psi or --psi-map");
    if (!m->told_psi() && (a.opt.psi || !a.psi_map.empty()))
      throw UsageError(std::string(command) + (a.opt.psi ? " --psi" : " --psi-map") + ": method " + a.method +
                       " is blind; --psi and --psi-map are for told-Psi methods");
    if (!a.psi_map.empty()) {
      told = read_scalar_map(a.psi_map, {"Psi", "Y", "R"});
      if (told.width != raw.width || told.height != raw.height)
        throw UsageError(std::string(command) + " --psi-map: " + std::to_string(told.width) + "x" + std::to_string(told.height) +
                         " does not match the raw's " + std::to_string(raw.width) + "x" + std::to_string(raw.height));
      told.channel_names = {"Psi"};
    }
    if (a.opt.psi) {
      check_number(std::string(command) + " --psi", *a.opt.psi, cfg.psi_min, cfg.psi_max);  // the camera's working range
      told = Image(raw.width, raw.height, {"Psi"}, float(*a.opt.psi));
    }
  }
  const simulate::Optics optics(cfg);
  m->prepare(cfg, optics);
  lap("prepared");
  const methods::MethodInput in{raw, told.empty() ? nullptr : &told, fs::path(a.out).parent_path() / (".scratch-" + fs::path(a.out).filename().string())};
  m->prepare_item(in);
  methods::MethodOutput o = m->run(in);
  lap("run");
  if (!in.scratch.empty()) fs::remove_all(in.scratch);
  return o;
}

}  // namespace

void register_methods(CLI::App& app) {
  for (const Task task : {Task::Restore, Task::Depth}) {
    const bool restore = task == Task::Restore;
    auto a = std::make_shared<Args>();
    a->method = restore ? "omp" : "sparse-depth";
    const char* name = restore ? "restore" : "depth";
    auto* c = app.add_subcommand(name, restore ? "All-in-focus RGB from a raw mosaic (extended depth of field)"
                                                 : "Psi and depth maps from a raw mosaic");
    c->add_option("--method", a->method, "One of:" + method_list(task))->capture_default_str();
    c->add_option("--camera", a->camera, "Camera preset or file (default: thesis-kowa, or a model's own camera)");
    c->add_option("--raw", a->raw, "Raw mosaic (raw.png from simulate)")->required();
    c->add_option("--out", a->out,
                  restore ? "Output image: .png (sRGB) or .exr (linear)"
                          : "Psi map (.exr, channel Psi); NAME_colour.png, NAME_confidence.exr, NAME_depth.exr beside it")
        ->required();
    auto* psi_opt = c->add_option("--psi", a->opt.psi, restore ? "The scene's Psi (told-Psi methods: omp-psi, wiener-psi)" : "constant-psi: the guess");
    if (restore)
      c->add_option("--psi-map", a->psi_map, "The scene's Psi per pixel (EXR, one channel or Psi; e.g. psi.exr of simulate): wiener-psi-map, hyper-laplacian-psi-map")
          ->excludes(psi_opt);
    c->add_option("--noise-dn", a->noise_dn, "AWGN sigma of the raw in 8-bit DN (default: the camera's)");
    add_method_options(c, a->opt, task);
    c->callback([a, c, task, name] {
      a->camera_given = c->get_option("--camera")->count() > 0;
      set_action([a, task, name] {
        const fs::path out(a->out), stem = out.parent_path() / out.stem();
        const std::vector<fs::path> inputs{a->raw};
        check_output(name, "--out", out, task == Task::Restore ? std::vector<std::string>{".png", ".exr"} : std::vector<std::string>{".exr"}, inputs);
        if (task == Task::Depth)
          for (const char* suffix : {"_colour.png", "_confidence.exr", "_depth.exr"}) check_output(name, "--out", stem.string() + suffix, {}, inputs);
        std::unique_ptr<methods::Method> m;
        simulate::CameraConfig cfg;
        const methods::MethodOutput o = run_one(*a, task, name, m, cfg);
        const auto t_run = std::chrono::steady_clock::now();
        nlohmann::json printed = {{"out", a->out}, {"method", m->id()}, {"camera", cfg.name}};
        if (task == Task::Restore) {
          write_image(out, out.extension() == ".exr" ? o.rgb : linear_to_srgb(o.rgb));
        } else {
          const simulate::Optics optics(cfg);
          write_image(out, o.psi);
          write_image(stem.string() + "_colour.png", reports::false_colour(o.psi, cfg.psi_min, cfg.psi_max, 12));
          if (!o.confidence.empty()) write_image(stem.string() + "_confidence.exr", o.confidence);
          write_image(stem.string() + "_depth.exr", simulate::depth_from_psi_image(optics, o.psi));  // Eq. 68
        }
        spdlog::debug("written: {:.3f} s after the run", std::chrono::duration<double>(std::chrono::steady_clock::now() - t_run).count());
        for (auto it = o.stats.begin(); it != o.stats.end(); ++it) printed[it.key()] = it.value();
        print_json(printed);
      });
    });
  }
}

}  // namespace phasebench::cli
