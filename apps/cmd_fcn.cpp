// The FCN depth estimator (methods/fcn) on the command line: `train fcn`, `depth --method fcn|fcn-discrete`
// (through depth_with_fcn), `fcn evaluate`, and the thesis's applications `refocus` and `pointcloud`.
#include <spdlog/spdlog.h>

#include <filesystem>

#include "cli_common.h"
#include "phasebench/core/error.h"
#include "phasebench/core/image_io.h"
#include "phasebench/methods/fcn/evaluate.h"
#include "phasebench/methods/fcn/train.h"
#include "phasebench/reports/panels.h"
#include "phasebench/simulate/applications.h"
#include "phasebench/simulate/optics.h"

namespace phasebench::cli {
namespace fs = std::filesystem;

namespace {
fcn::DepthModel load_fcn(const std::string& model) {
  return fcn::load_model(model.empty() ? fcn::default_model_dir() : fs::path(model));
}
Image read_channels(const std::string& path, const std::string& what, int channels) {
  const Image img = read_image(path);
  if (img.channels < channels)
    throw UsageError(what + " " + path + ": expected " + std::to_string(channels) + " channel(s), got " + std::to_string(img.channels));
  return img;
}
}  // namespace

void depth_with_fcn(const std::string& method, const std::string& model, const std::string& camera, const Image& raw,
                    const fs::path& out) {
  fcn::DepthModel m = load_fcn(model);
  if (!camera.empty()) {
    const simulate::CameraConfig c = simulate::load_camera(camera);
    if (c.mask.radii != m.camera.mask.radii || c.mask.phases_rad != m.camera.mask.phases_rad || c.focus_distance_m != m.camera.focus_distance_m)
      throw UsageError("--camera " + camera + ": its mask or focus differs from the camera the FCN model was trained for (" +
                       "the model's camera.json); image the raw with that camera, or leave --camera out");
  }
  const fcn::Output o = method == "fcn" ? fcn::Output::Continuous : fcn::Output::Discrete;
  const fcn::DepthEstimate e = fcn::estimate_depth(m, raw, o, globals().threads);
  const simulate::Optics optics(m.camera);
  write_image(out, e.psi);
  const fs::path stem = out.parent_path() / out.stem();
  write_image(stem.string() + "_colour.png", reports::false_colour(e.psi, m.camera.psi_min, m.camera.psi_max, 12));
  write_image(stem.string() + "_confidence.exr", e.confidence);
  Image z(e.psi.width, e.psi.height, {"Z"});
  for (std::size_t i = 0; i < z.data.size(); ++i) z.data[i] = float(optics.depth_from_psi(e.psi.data[i]));  // Eq. 68
  write_image(stem.string() + "_depth.exr", z);
  print_json({{"out", out.string()}, {"method", method}, {"seconds", e.seconds}, {"camera", m.camera.name}});
}

void register_fcn(CLI::App& app) {
  {  // train fcn
    CLI::App* train = app.get_subcommand("train");
    struct A {
      std::string spec, out, work = "out/train/fcn";
    };
    auto a = std::make_shared<A>();
    auto* f = train->add_subcommand("fcn", "Train the FCN depth estimator with a jointly learned mask (Ch. 5): classifier, FCN, regression");
    f->add_option("--spec", a->spec, "Training spec (JSON; configs/fcn/*.json)")->required();
    f->add_option("--out", a->out, "Model folder (model.pt, model.json, camera.json, plots, validation)")->required();
    f->add_option("--work", a->work, "Folder of checkpoints and the images set imaged with the learned mask")->capture_default_str();
    f->callback([a] {
      set_action([a] {
        const fcn::FcnTrainSpec spec = fcn::load_fcn_train_spec(a->spec);
        const fcn::DepthModel m = fcn::train_fcn(spec, a->out, fs::path(a->work) / spec.name);
        print_json({{"out", a->out}, {"training", m.provenance}});
      });
    });
  }
  {  // fcn evaluate
    auto* g = app.add_subcommand("fcn", "FCN depth model tools");
    g->require_subcommand(1);
    struct A {
      std::string model, images, out, split = "test";
    };
    auto a = std::make_shared<A>();
    auto* e = g->add_subcommand("evaluate", "Confusion matrix, top-1/+-1, MAD, MAPE, error vs Psi, textureless, Fig. 52 on an images set");
    e->add_option("--model", a->model, "Model folder (default: models/fcn/default)");
    e->add_option("--images", a->images, "An images set imaged with the model's camera (camera.json)")->required();
    e->add_option("--split", a->split, "Split to score")->capture_default_str();
    e->add_option("--out", a->out, "Report folder")->required();
    e->callback([a] {
      set_action([a] {
        fcn::DepthModel m = load_fcn(a->model);
        const fcn::FcnEvaluation ev = fcn::evaluate_fcn(m, a->images, a->split);
        fcn::write_evaluation(ev, m.camera, a->out, m.continuous ? "FCN (continuous)" : "FCN (discrete)");
        print_json(ev.to_json());
      });
    });
  }
  {  // refocus
    struct A {
      std::string rgb, depth, out, camera = "thesis-kowa";
      double focus_m = 1, f_number = 1.8;
      int layers = 32;
    };
    auto a = std::make_shared<A>();
    auto* r = app.add_subcommand("refocus", "Refocus an all-in-focus image with a depth map: DSLR-like shallow depth of field (Sec. 4.6.3)");
    r->add_option("--rgb", a->rgb, "All-in-focus linear RGB (.exr), e.g. from `restore`")->required();
    r->add_option("--depth", a->depth, "Depth in metres (.exr, channel Z), e.g. NAME_depth.exr from `depth`")->required();
    r->add_option("--camera", a->camera, "Camera (focal length, pixel pitch)")->capture_default_str();
    r->add_option("--focus-m", a->focus_m, "Distance kept sharp")->capture_default_str()->check(CLI::PositiveNumber);
    r->add_option("--f-number", a->f_number, "F-number of the synthetic lens")->capture_default_str()->check(CLI::PositiveNumber);
    r->add_option("--layers", a->layers, "Depth layers")->capture_default_str()->check(CLI::Range(1, 1024));
    r->add_option("--out", a->out, "Refocused image (.exr linear, or .png sRGB)")->required();
    r->callback([a] {
      set_action([a] {
        const Image rgb = read_channels(a->rgb, "--rgb", 3), z = read_channels(a->depth, "--depth", 1);
        simulate::RefocusOptions o;
        o.focus_m = a->focus_m;
        o.f_number = a->f_number;
        o.layers = a->layers;
        const simulate::CameraConfig cam = simulate::load_camera(a->camera);
        const Image out = simulate::refocus(rgb, z, cam, o);
        write_image(a->out, fs::path(a->out).extension() == ".exr" ? out : linear_to_srgb(out));
        print_json({{"out", a->out}, {"focus_m", o.focus_m}, {"f_number", o.f_number}});
      });
    });
  }
  {  // pointcloud
    struct A {
      std::string rgb, depth, out, camera = "thesis-kowa";
      int stride = 1;
    };
    auto a = std::make_shared<A>();
    auto* p = app.add_subcommand("pointcloud", "Coloured point cloud (binary PLY) from an all-in-focus image and a depth map (Sec. 5.6)");
    p->add_option("--rgb", a->rgb, "All-in-focus linear RGB (.exr)")->required();
    p->add_option("--depth", a->depth, "Depth in metres (.exr)")->required();
    p->add_option("--camera", a->camera, "Camera (intrinsics: pixel pitch, image distance)")->capture_default_str();
    p->add_option("--stride", a->stride, "Keep every n-th pixel in x and y")->capture_default_str()->check(CLI::Range(1, 64));
    p->add_option("--out", a->out, "Point cloud (.ply)")->required();
    p->callback([a] {
      set_action([a] {
        const Image rgb = read_channels(a->rgb, "--rgb", 3), z = read_channels(a->depth, "--depth", 1);
        const std::size_t n = simulate::write_point_cloud(a->out, rgb, z, simulate::load_camera(a->camera), a->stride);
        print_json({{"out", a->out}, {"vertices", n}});
      });
    });
  }
}

}  // namespace phasebench::cli
