// phasebench render: procedural Blender scenes rendered headless (render/, scenes/).
#include <spdlog/spdlog.h>

#include "cli_common.h"
#include "phasebench/core/error.h"
#include "phasebench/render/render.h"

namespace phasebench::cli {

void register_render(CLI::App& app) {
  struct A {
    std::string preset = "quick", out, shard = "0/1", camera = "thesis-kowa", blender = "blender", images;
    int count = 4;
    bool resume = false;
    double timeout = 900;
  };
  auto a = std::make_shared<A>();
  auto* r = app.add_subcommand("render", "Render procedural indoor/outdoor RGBD scenes with Blender (Cycles, CPU)");
  r->add_option("--preset", a->preset, "quick (256x128, 32 samples), tauagent (1024x512, 128 samples) or fcn (512x256, 32 samples)")
      ->capture_default_str()->check(CLI::IsMember({"quick", "tauagent", "fcn"}));
  r->add_option("--count", a->count, "Scenes in the set")->capture_default_str()->check(CLI::Range(1, 100000));
  r->add_option("--out", a->out, "Output folder (items/<scene>/, manifest.json)")->required();
  r->add_option("--shard", a->shard, "I/N: render the scenes with index % N == I")->capture_default_str();
  r->add_flag("--resume", a->resume, "Finish a set: scenes with meta.json and the same spec are skipped");
  r->add_option("--camera", a->camera, "Camera preset or file (lens, sensor, working range)")->capture_default_str();
  r->add_option("--blender", a->blender, "Blender executable")->capture_default_str();
  r->add_option("--timeout-s", a->timeout, "Per-scene Blender time limit")->capture_default_str();
  r->add_option("--images", a->images, "Folder of images for posters and textures (default ../shared/data/natural: Kodak is for evaluation only)");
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
      o.threads = globals().threads > 0 ? globals().threads : 2;
      if (!a->images.empty()) o.image_dir = a->images;
      const auto cam = simulate::load_camera(a->camera);
      const auto rep = render::render_set(a->preset, a->count, a->out, si, sn, a->resume, cam, o, globals().seed);
      print_json({{"out", a->out}, {"scenes", rep.scenes}, {"rendered", rep.rendered}, {"skipped", rep.skipped},
                  {"seconds", rep.seconds}});
    });
  });
}

}  // namespace phasebench::cli
