// The thesis's applications of an all-in-focus image with a depth map: `refocus` (DSLR-like shallow
// depth of field, Sec. 4.6.3) and `pointcloud` (Sec. 5.6).
#include <cmath>
#include <filesystem>

#include "cli_common.h"
#include "phasebench/core/error.h"
#include "phasebench/core/image_io.h"
#include "phasebench/simulate/applications.h"

namespace phasebench::cli {
namespace fs = std::filesystem;

namespace {
// Linear RGB (EXR as stored, PNG/JPEG decoded from sRGB); NaN or inf refused naming the pixel.
Image read_rgb(const std::string& command, const std::string& path) {
  try {
    return read_linear_rgb(path);
  } catch (const Error& e) {
    throw UsageError(command + " --rgb: " + e.what());
  }
}
// Depth in metres from a float EXR (channel Z or Depth, or its only channel). +inf means infinitely
// far; NaN, zero or negative depth is refused naming the first pixel (no silent "treat as infinity").
Image read_depth(const std::string& command, const std::string& path, const Image& rgb) {
  Image z;
  try {
    z = read_scalar_map(path, {"Z", "Depth", "depth"});
  } catch (const Error& e) {
    throw UsageError(command + " --depth: " + e.what());
  }
  if (z.width != rgb.width || z.height != rgb.height)
    throw UsageError(command + ": --depth is " + std::to_string(z.width) + "x" + std::to_string(z.height) + " but --rgb is " +
                     std::to_string(rgb.width) + "x" + std::to_string(rgb.height));
  const PixelScan bad = scan_invalid_depth(z);
  if (bad.count)
    throw UsageError(command + " --depth " + path + ": " + std::to_string(bad.count) + " pixel(s) hold no valid depth (NaN, 0 or negative; " +
                     "+inf is allowed), first " + bad.first(z));
  return z;
}
}  // namespace

void register_applications(CLI::App& app) {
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
        check_output("refocus", "--out", a->out, {".exr", ".png"}, {a->rgb, a->depth});
        const Image rgb = read_rgb("refocus", a->rgb), z = read_depth("refocus", a->depth, rgb);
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
        check_output("pointcloud", "--out", a->out, {".ply"}, {a->rgb, a->depth});
        const Image rgb = read_rgb("pointcloud", a->rgb), z = read_depth("pointcloud", a->depth, rgb);
        const std::size_t n = simulate::write_point_cloud(a->out, rgb, z, simulate::load_camera(a->camera), a->stride);
        print_json({{"out", a->out}, {"vertices", n}});
      });
    });
  }
}

}  // namespace phasebench::cli
