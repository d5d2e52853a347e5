// simulate: one all-in-focus RGB(D) input -> what the phase-coded camera records.
#include <spdlog/spdlog.h>

#include <cmath>
#include <filesystem>
#include <optional>

#include "cli_common.h"
#include "phasebench/core/folder_lock.h"
#include "phasebench/core/error.h"
#include "phasebench/core/image_io.h"
#include "phasebench/core/sha256.h"
#include "phasebench/simulate/capture.h"

namespace phasebench::cli {
using namespace phasebench::simulate;

void register_simulate(CLI::App& app) {
  struct A {
    std::string camera = "thesis-kowa", rgb, depth, psi_map, out, model = "occlusion", invalid = "error";
    std::optional<double> psi;
    double background_m = 1e9;
    bool no_noise = false, raw_exr = false, continuous_psi = false;
    double psf_tolerance = 0;
    int occlusion_group = 1;
  };
  auto a = std::make_shared<A>();
  auto* c = app.add_subcommand("simulate", "Image an all-in-focus RGB + depth (or Psi) through the coded camera: raw mosaic, coded RGB, truth");
  c->add_option("--camera", a->camera, "Camera preset (configs/cameras) or JSON file")->capture_default_str();
  c->add_option("--rgb", a->rgb, "All-in-focus image: linear EXR, or sRGB PNG/JPEG (linearised)")->required();
  auto* g_depth = c->add_option("--depth", a->depth, "Planar depth in metres (EXR; one channel or Z)");
  auto* g_psi = c->add_option("--psi", a->psi, "One constant Psi for the whole image");
  auto* g_map = c->add_option("--psi-map", a->psi_map, "Per-pixel Psi (EXR; one channel or Psi)");
  g_depth->excludes(g_psi)->excludes(g_map);
  g_psi->excludes(g_map);
  c->add_option("--out", a->out, "Output folder")->required();
  c->add_option("--model", a->model, "Blur model: occlusion (Ikoma 2021 layered compositing) or linear (thesis)")
      ->check(CLI::IsMember({"linear", "occlusion"}))
      ->capture_default_str();
  c->add_option("--invalid-depth", a->invalid, "NaN/zero/negative depth: error, far (as background) or mask (as background, marked invalid)")
      ->check(CLI::IsMember({"error", "far", "mask"}))
      ->capture_default_str();
  c->add_option("--background-m", a->background_m, "Depths at or beyond this are background (Blender writes 1e10)")
      ->capture_default_str();
  c->add_option("--psf-basis-tolerance", a->psf_tolerance,
                 "Linear model through the low-rank PSF basis: the bound on every bin's kernel error (L1), e.g. 1e-4; 0 = exact kernels")
      ->check(CLI::Range(0.0, 0.5))
      ->capture_default_str();
  c->add_option("--occlusion-group", a->occlusion_group,
                 "Occlusion model: resolve occlusion between groups of this many adjacent Psi bins, linear inside each "
                 "(faster, approximate; README \"Speed\"); 1 = the exact model")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  c->add_flag("--continuous-psi", a->continuous_psi, "With the basis: image every pixel at its unquantised Psi (no 0.1 steps)");
  c->add_flag("--no-noise", a->no_noise, "Clip and quantise only");
  c->add_flag("--raw-exr", a->raw_exr, "Also write raw.exr (float mosaic)");
  c->callback([a] {
    set_action([a] {
      if (a->depth.empty() && !a->psi && a->psi_map.empty())
        throw UsageError("simulate: give one of --depth, --psi or --psi-map");
      // Nothing simulate writes may land on an input (an --rgb inside its own --out, say).
      check_output_folder("simulate", "--out", a->out,
                          {"raw.png", "raw.exr", "aif.exr", "coded_rgb.exr", "psi.exr", "labels.png", "depth.exr", "valid.png", "preview.png",
                           "meta.json"},
                          {a->rgb, a->depth, a->psi_map});
      const FolderLock lock(a->out, "simulate --out");  // two captures in one folder would mix their files
      check_number("simulate --background-m", a->background_m, 1e-6, 1e300);
      const CameraConfig cfg = load_camera(a->camera);
      if (a->psi) check_number("simulate --psi", *a->psi, cfg.psi_min, cfg.psi_max);
      const Optics optics(cfg);
      const Image rgb = read_linear_rgb(a->rgb);
      PsiMapOptions mo;
      mo.invalid = parse_invalid_policy(a->invalid);
      mo.background_depth_m = a->background_m;
      nlohmann::json inputs = {{"rgb", a->rgb}, {"rgb_sha256", sha256_file(a->rgb)}};
      PsiMap map;
      if (!a->depth.empty()) {
        const Image z = read_scalar_map(a->depth, {"Z", "Depth", "V", "R"});
        if (z.width != rgb.width || z.height != rgb.height)
          throw UsageError("--depth: " + std::to_string(z.width) + "x" + std::to_string(z.height) +
                           " does not match the RGB image's " + std::to_string(rgb.width) + "x" + std::to_string(rgb.height));
        map = psi_map_from_depth(optics, z, mo);
        inputs["depth"] = a->depth;
        inputs["depth_sha256"] = sha256_file(a->depth);
      } else if (!a->psi_map.empty()) {
        const Image p = read_scalar_map(a->psi_map, {"Psi", "Y", "R"});
        if (p.width != rgb.width || p.height != rgb.height)
          throw UsageError("--psi-map: size does not match the RGB image");
        map = psi_map_from_psi(cfg, p, mo);
        inputs["psi_map"] = a->psi_map;
      } else {
        map = constant_psi_map(cfg, rgb.width, rgb.height, *a->psi);
        inputs["psi"] = *a->psi;
      }
      if (map.clamped_near + map.clamped_far > 0)
        spdlog::warn("{} pixels ({:.2f}%) lie outside Psi [{}, {}] and were clamped", map.clamped_near + map.clamped_far,
                     100 * map.clamped_fraction(), cfg.psi_min, cfg.psi_max);
      CaptureOptions co;
      co.imaging.model = parse_blur_model(a->model);
      if (!(a->psf_tolerance >= 0 && a->psf_tolerance <= 0.5))  // also NaN, which a range check lets through
        throw UsageError("--psf-basis-tolerance: expected a number in [0, 0.5], got " + std::to_string(a->psf_tolerance));
      co.imaging.lowrank_tolerance = a->psf_tolerance;
      co.imaging.continuous_psi = a->continuous_psi;
      co.imaging.occlusion_group_bins = a->occlusion_group;
      if (a->occlusion_group > 1 && co.imaging.model != BlurModel::Occlusion)
        throw UsageError("--occlusion-group: groups the occlusion model's layers; the linear model has none (drop --model linear)");
      if (a->psf_tolerance > 0 && co.imaging.model != BlurModel::Linear)
        throw UsageError("--psf-basis-tolerance: the low-rank PSF basis serves the linear model only (add --model linear)");
      if (a->continuous_psi && !(a->psf_tolerance > 0))
        throw UsageError("--continuous-psi needs --psf-basis-tolerance > 0 (e.g. 1e-4)");
      co.noise = !a->no_noise;
      co.raw_exr = a->raw_exr;
      PsfCache psfs(optics);
      const std::uint64_t seed = globals().seed;
      spdlog::info("imaging {}x{} with {} Psi bins ({} model)", rgb.width, rgb.height, map.occupied_bins().size(), a->model);
      const Capture cap = simulate_capture(rgb, map, psfs, cfg.sensor, co, seed);
      const auto meta = write_capture(a->out, cap, map, optics, co, seed, {{"inputs", inputs}});
      spdlog::info("wrote {} (PSFs {:.2f} s, blur {:.2f} s, sensor {:.2f} s)", a->out, cap.stats.psf_seconds,
                   cap.stats.blur_seconds, cap.sensor_seconds);
      print_json({{"out", a->out}, {"psi", meta["psi"]}, {"timings_s", meta["timings_s"]}, {"files", meta["files"]}});
    });
  });
}

}  // namespace phasebench::cli
