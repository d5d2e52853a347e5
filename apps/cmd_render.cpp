// phasebench render: procedural Blender scenes rendered headless (render/, scenes/).
#include <spdlog/spdlog.h>

#include "cli_common.h"
#include "phasebench/core/atomic_file.h"
#include "phasebench/core/error.h"
#include "phasebench/core/image_io.h"
#include "phasebench/core/json_fields.h"
#include "phasebench/render/postprocess.h"
#include "phasebench/render/render.h"

namespace phasebench::cli {

void register_render(CLI::App& app) {
  struct A {
    std::string preset = "quick", out, shard = "0/1", camera = "thesis-kowa", blender = "blender", images;
    std::string view = "dataset";
    int count = 4, samples = 0, guide_samples = -1, adaptive_min_samples = 0;
    double adaptive_threshold = 0, filter_width = 0;
    long long render_seed = -1;
    bool resume = false, keep_passes = false, light_passes = false, no_denoise = false;
    double timeout = 900;
  };
  auto a = std::make_shared<A>();
  auto* r = app.add_subcommand("render", "Render procedural indoor/outdoor RGBD scenes with Blender (Cycles, CPU)");
  r->add_option("--preset", a->preset, "quick (256x128), tauagent (1024x512) or fcn (512x256): furnished indoor and outdoor places, denoised")
      ->capture_default_str()->check(CLI::IsMember({"quick", "tauagent", "fcn"}));
  r->add_option("--count", a->count, "Scenes in the set")->capture_default_str()->check(CLI::Range(1, 100000));
  r->add_option("--out", a->out, "Output folder (items/<scene>/, manifest.json)")->required();
  r->add_option("--shard", a->shard, "I/N: render the scenes with index % N == I")->capture_default_str();
  r->add_flag("--resume", a->resume, "Finish a set: scenes with meta.json and the same spec are skipped");
  r->add_option("--camera", a->camera, "Camera preset or file (lens, sensor, working range)")->capture_default_str();
  r->add_option("--samples", a->samples, "Cycles samples instead of the preset's (e.g. 1024 for a reference)")->check(CLI::Range(1, 65536));
  r->add_option("--guide-samples", a->guide_samples, "Samples of the albedo/normal pass the denoiser is guided by (0: from the colour render)")
      ->check(CLI::Range(0, 65536));
  r->add_option("--filter-width", a->filter_width, "Cycles' pixel filter width in pixels instead of the preset's 0.01 (point sampling; "
                 "Blender's default is 1.5)")->check(CLI::Range(0.01, 10.0));
  r->add_option("--render-seed", a->render_seed, "Cycles sampling seed: the same scenes with other render noise")->check(CLI::Range(0LL, 2147483646LL));
  r->add_option("--view", a->view, "dataset: a 40-degree render camera, the scene at real scale within the working range; "
                 "physical: the coded camera's own view")->capture_default_str()->check(CLI::IsMember({"dataset", "physical"}));
  r->add_option("--adaptive-threshold", a->adaptive_threshold, "Cycles' adaptive sampling noise threshold (0: off; samples then the most a pixel gets)")
      ->check(CLI::Range(0.0, 1.0));
  r->add_option("--adaptive-min-samples", a->adaptive_min_samples, "With adaptive sampling: the fewest samples a pixel gets (0: automatic)")
      ->check(CLI::Range(0, 65536));
  r->add_flag("--no-denoise", a->no_denoise, "Keep the frame as Cycles rendered it (for a many-sample reference)");
  r->add_flag("--light-passes", a->light_passes, "Render the colour split by light path and denoise each path apart");
  r->add_flag("--keep-passes", a->keep_passes, "Keep Blender's raw passes in <scene>/passes/ (render-denoise reads them)");
  r->add_option("--blender", a->blender, "Blender executable")->capture_default_str();
  r->add_option("--timeout-s", a->timeout, "Per-scene Blender time limit")->capture_default_str();
  r->add_option("--images", a->images, "Folder of photographic textures (default: ../shared/data/natural, the GIMP patterns and MyPaint papers; evaluation-only folders are refused)");
  r->callback([a] {
    set_action([a] {
      int si = 0, sn = 1;
      char slash = 0;
      if (std::sscanf(a->shard.c_str(), "%d%c%d", &si, &slash, &sn) != 3 || slash != '/')
        throw UsageError("--shard: expected I/N, got \"" + a->shard + "\"");
      check_number("--timeout-s", a->timeout, 1, 1e6);
      check_output_folder("render", "--out", a->out, {"manifest.json"}, {});
      render::RenderOptions o;
      o.blender = a->blender;
      o.timeout_s = a->timeout;
      o.samples = a->samples;
      o.guide_samples = a->guide_samples;
      o.filter_width_px = a->filter_width;
      o.render_seed = a->render_seed;
      o.physical_view = a->view == "physical";
      o.keep_passes = a->keep_passes;
      o.light_passes = a->light_passes;
      o.denoise = !a->no_denoise;
      o.adaptive_threshold = a->adaptive_threshold;
      o.adaptive_min_samples = a->adaptive_min_samples;
      o.threads = globals().threads > 0 ? globals().threads : 2;
      if (!a->images.empty()) o.image_dir = a->images;
      const auto cam = simulate::load_camera(a->camera);
      const auto rep = render::render_set(a->preset, a->count, a->out, si, sn, a->resume, cam, o, globals().seed);
      print_json({{"out", a->out}, {"scenes", rep.scenes}, {"rendered", rep.rendered}, {"skipped", rep.skipped},
                  {"seconds", rep.seconds}});
    });
  });

  // render-denoise: the same Cycles samples denoised again with other filter settings (the
  // denoiser's parameters compared without rendering again; render --keep-passes keeps the input).
  struct D {
    std::string scene, out;
    render::DenoiseOptions o;
  };
  auto dn = std::make_shared<D>();
  auto* rd = app.add_subcommand("render-denoise", "Denoise a render kept with --keep-passes again with other filter settings");
  rd->add_option("--scene", dn->scene, "Scene folder rendered with --keep-passes")->required()->check(CLI::ExistingDirectory);
  rd->add_option("--out", dn->out, "Output scene folder (rgb.exr, depth.exr, albedo.exr, preview.png, meta.json)")->required();
  rd->add_option("--diameter", dn->o.diameter_px, "Joint bilateral window (px)")->capture_default_str()->check(CLI::Range(1, 99));
  rd->add_option("--sigma-space", dn->o.sigma_space_px, "Spatial sigma (px)")->capture_default_str()->check(CLI::Range(0.1, 100.0));
  rd->add_option("--sigma-guide", dn->o.sigma_guide, "Guide sigma (normal components; log depth scaled by --depth-weight)")
      ->capture_default_str()->check(CLI::Range(1e-4, 10.0));
  rd->add_option("--depth-weight", dn->o.depth_weight, "Weight of log depth in the guide")->capture_default_str()->check(CLI::Range(0.0, 1000.0));
  rd->add_option("--direct-diameter", dn->o.direct_diameter_px, "Light paths: window of the direct-light filter (px)")
      ->capture_default_str()->check(CLI::Range(1, 99));
  rd->add_option("--direct-sigma-space", dn->o.direct_sigma_space_px, "Light paths: spatial sigma of the direct-light filter (0: unfiltered)")
      ->capture_default_str()->check(CLI::Range(0.0, 100.0));
  rd->add_option("--direct-sigma-guide", dn->o.direct_sigma_guide, "Light paths: guide sigma of the direct-light filter")
      ->capture_default_str()->check(CLI::Range(1e-4, 10.0));
  rd->add_flag("!--combined", dn->o.light_paths, "Denoise the combined colour even where light passes exist");
  rd->add_option("--albedo-floor", dn->o.albedo_floor, "Albedo below which the illumination is not divided out")
      ->capture_default_str()->check(CLI::Range(1e-6, 1.0));
  rd->callback([dn] {
    set_action([dn] {
      namespace fs = std::filesystem;
      const fs::path s = dn->scene;
      check_output_folder("render-denoise", "--out", dn->out, {"rgb.exr", "depth.exr", "albedo.exr", "preview.png", "meta.json"},
                          {s / "rgb.exr", s / "depth.exr", s / "albedo.exr", s / "meta.json", s / "preview.png"});
      print_json(render::redenoise_scene(dn->scene, dn->out, dn->o));
    });
  });

  // render-check: two renders of one spec with different Cycles seeds (render_seed), and optionally
  // a many-sample reference: noise, bias and texture kept, on edges and textured areas.
  struct C {
    std::string a, b, reference;
  };
  auto c = std::make_shared<C>();
  auto* rc = app.add_subcommand("render-check", "Noise (DN), bias and texture power of a render against another seed and a reference");
  rc->add_option("--a", c->a, "Scene folder (rgb.exr, depth.exr, albedo.exr)")->required()->check(CLI::ExistingDirectory);
  rc->add_option("--b", c->b, "The same spec rendered with another render_seed")->required()->check(CLI::ExistingDirectory);
  rc->add_option("--reference", c->reference, "The same spec rendered with many samples")->check(CLI::ExistingDirectory);
  rc->callback([c] {
    set_action([c] {
      namespace fs = std::filesystem;
      // Each render was exposed on its own (meta.post.exposure_scale, a percentile of its own noisy
      // pixels): bring b and the reference to a's exposure so that only render noise differs.
      auto scale_of = [](const fs::path& d) {
        const auto m = load_json_file((d / "meta.json").string());
        return m.contains("post") ? m["post"].value("exposure_scale", 1.0) : 1.0;
      };
      auto load = [&](const fs::path& d, double to_scale) {
        Image img = read_image(d / "rgb.exr", ReadOptions{{"R", "G", "B"}});
        const double k = to_scale / scale_of(d);
        for (float& v : img.data) v = float(v * k);
        return img;
      };
      const double sa = scale_of(c->a);
      const Image ra = load(c->a, sa);
      const Image rb = load(c->b, sa);
      const Image z = read_image(fs::path(c->a) / "depth.exr", ReadOptions{{"Z"}});
      Image ref, albedo;
      if (!c->reference.empty()) ref = load(c->reference, sa);
      if (fs::exists(fs::path(c->a) / "albedo.exr")) albedo = read_image(fs::path(c->a) / "albedo.exr", ReadOptions{{"R", "G", "B"}});
      if (!ra.same_shape(rb) || (!ref.empty() && !ra.same_shape(ref)))
        throw UsageError("render-check: --a, --b and --reference must be renders of one size");
      print_json(render::compare_renders(ra, rb, z, ref.empty() ? nullptr : &ref, albedo.empty() ? nullptr : &albedo));
    });
  });
}

}  // namespace phasebench::cli
