// phasebench reproduce imaging: what the coded image formation does, in pictures with the numbers
// behind them: the linear and occlusion-aware models at an occlusion edge (texture and uniform
// radiance), a Kodak image at Psi = 8 (the Table 2 input) and a 2.5D planes scene (Fig. 36 style).
#include <algorithm>
#include <cmath>
#include <filesystem>

#include "cli_common.h"
#include "phasebench/core/folder_lock.h"
#include "phasebench/core/atomic_file.h"
#include "phasebench/core/image_io.h"
#include "phasebench/metrics/image_metrics.h"
#include "phasebench/reports/panels.h"
#include "phasebench/reports/plot.h"
#include "phasebench/simulate/capture.h"
#include "phasebench/simulate/dataset.h"

namespace phasebench::cli {
namespace fs = std::filesystem;
using namespace simulate;

namespace {
struct Rect {
  int x0, y0, x1, y1;  // half-open
  bool contains(int x, int y) const { return x >= x0 && x < x1 && y >= y0 && y < y1; }
};

// A Psi image: `back` everywhere, `front` inside the rectangle.
Image two_plane_psi(int w, int h, double back, double front, const Rect& r) {
  Image p(w, h, {"Psi"}, static_cast<float>(back));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (r.contains(x, y)) p.at(x, y) = static_cast<float>(front);
  return p;
}

Image abs_diff_scaled(const Image& a, const Image& b, float gain) {
  Image d(a.width, a.height, a.channel_names);
  for (std::size_t i = 0; i < a.data.size(); ++i) d.data[i] = std::min(1.0f, gain * std::abs(a.data[i] - b.data[i]));
  return d;
}

std::vector<double> row_profile(const Image& img, int c, int y) {
  std::vector<double> v(img.width);
  for (int x = 0; x < img.width; ++x) v[x] = img.at(x, y, c);
  return v;
}

std::vector<double> iota_vec(int n) {
  std::vector<double> v(n);
  for (int i = 0; i < n; ++i) v[i] = i;
  return v;
}

// Largest |value - ref| over a channel, and how far (pixels) from the rectangle's left/right edges
// deviations above `tol` reach along the middle row.
nlohmann::json deviation_stats(const Image& img, float ref, const Rect& r, double tol) {
  double worst = 0;
  for (float v : img.data) worst = std::max(worst, static_cast<double>(std::abs(v - ref)));
  const int y = (r.y0 + r.y1) / 2;
  int reach = 0;
  for (int x = 0; x < img.width; ++x) {
    bool dev = false;
    for (int c = 0; c < img.channels; ++c) dev = dev || std::abs(img.at(x, y, c) - ref) > tol;
    if (dev) reach = std::max(reach, std::min(std::abs(x - r.x0), std::abs(x - r.x1)));
  }
  return {{"max_abs_deviation", worst}, {"deviation_reach_px_at_1pct", reach}};
}

void reproduce_imaging(const fs::path& out, const std::string& camera) {
  const FolderLock lock(out, "reproduce imaging --out");
  fs::create_directories(out);
  const CameraConfig cfg = load_camera(camera);
  const Optics optics(cfg);
  PsfCache psfs(optics);
  const fs::path kodak = shared_data_dir() / "kodak";
  nlohmann::json notes = {{"camera", camera}};
  ImagingOptions lin, occ;
  lin.model = BlurModel::Linear;
  occ.model = BlurModel::Occlusion;
  const double psi_back = 0, psi_front = 8;
  const int W = 256, H = 128;
  const Rect rect{96, 24, 200, 104};
  const int mid = (rect.y0 + rect.y1) / 2;
  notes["occlusion_edge"] = {{"size", {W, H}}, {"psi_background", psi_back}, {"psi_foreground", psi_front},
                             {"foreground_rect_xyxy", {rect.x0, rect.y0, rect.x1, rect.y1}}, {"profile_row", mid}};
  const PsiMap edge_map = psi_map_from_psi(cfg, two_plane_psi(W, H, psi_back, psi_front, rect));

  {  // (a) textured background (kodim01 crop) behind a textured near object (kodim14 crop)
    const Image back = crop(read_linear_rgb(kodak / "kodim01.png"), 200, 150, W, H);
    const Image front = crop(read_linear_rgb(kodak / "kodim14.png"), 300, 150, W, H);
    Image aif = back;
    for (int c = 0; c < 3; ++c)
      for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x)
          if (rect.contains(x, y)) aif.at(x, y, c) = front.at(x, y, c);
    const Image l = form_coded_image(aif, edge_map, psfs, lin);
    const Image o = form_coded_image(aif, edge_map, psfs, occ);
    const Image montage = reports::side_by_side(
        {linear_to_srgb(aif), linear_to_srgb(l), linear_to_srgb(o), abs_diff_scaled(linear_to_srgb(l), linear_to_srgb(o), 4)});
    write_image(out / "occlusion_edge_texture.png", montage);
    double mad = 0, mx = 0;
    for (std::size_t i = 0; i < l.data.size(); ++i) {
      const double d = std::abs(l.data[i] - o.data[i]);
      mad += d;
      mx = std::max(mx, d);
    }
    const double psnr_lo = metrics::psnr(o, l, 1.0);
    notes["occlusion_edge"]["texture"] = {{"mean_abs_linear_minus_occlusion", mad / static_cast<double>(l.data.size())},
                                          {"max_abs_linear_minus_occlusion", mx},
                                          {"psnr_linear_vs_occlusion_db", psnr_lo}};
    const Image ll = luma(l), ol = luma(o), al = luma(aif);
    reports::LinePlot p{"Occlusion edge, luma along row " + std::to_string(mid) + " (near object Psi = 8 over Psi = 0)",
                        "x (px)", "linear luma", {}, 0, 0};
    p.series = {{"all-in-focus", iota_vec(W), row_profile(al, 0, mid)},
                {"linear model", iota_vec(W), row_profile(ll, 0, mid)},
                {"occlusion model", iota_vec(W), row_profile(ol, 0, mid)}};
    reports::write_plot(p, out / "occlusion_edge_texture_profile.svg");
  }
  {  // (b) uniform radiance: a correct model must leave it uniform whatever the depth map
    const float g = 0.5f;
    const Image aif(W, H, 3, g);
    const Image l = form_coded_image(aif, edge_map, psfs, lin);
    const Image o = form_coded_image(aif, edge_map, psfs, occ);
    notes["occlusion_edge"]["uniform_0.5"] = {{"linear", deviation_stats(l, g, rect, 0.01)},
                                             {"occlusion", deviation_stats(o, g, rect, 0.01)}};
    reports::LinePlot p{"Uniform radiance 0.5 across the occlusion edge (row " + std::to_string(mid) + ")", "x (px)",
                        "linear value", {}, 0, 0};
    for (int c = 0; c < 3; ++c) {
      p.series.push_back({"linear, " + cfg.channels[c].name, iota_vec(W), row_profile(l, c, mid)});
      p.series.push_back({"occlusion, " + cfg.channels[c].name, iota_vec(W), row_profile(o, c, mid)});
    }
    reports::write_plot(p, out / "occlusion_edge_uniform_profile.svg");
    write_image(out / "occlusion_edge_uniform.png",
                reports::side_by_side({linear_to_srgb(l), linear_to_srgb(o), abs_diff_scaled(l, o, 10)}));
  }
  {  // (c) Kodak kodim05 at Psi = 8 through the whole sensor chain (the Table 2 input)
    const Image aif = read_linear_rgb(kodak / "kodim05.png");
    const PsiMap m = constant_psi_map(cfg, aif.width, aif.height, 8);
    CaptureOptions co;
    co.imaging = occ;
    const Capture cap = simulate_capture(aif, m, psfs, psfs.optics().config().sensor, co, 5);
    write_image(out / "kodim05_psi8.png",
                reports::shrink(reports::side_by_side({linear_to_srgb(aif), linear_to_srgb(cap.coded_rgb), linear_to_srgb(cap.preview)}), 2));
    notes["kodim05_psi8"] = {
        {"psnr_coded_vs_aif_db", metrics::psnr(aif, cap.coded_rgb, 1.0)},
        {"psnr_preview_vs_coded_db", metrics::psnr(cap.coded_rgb, cap.preview, 1.0)},
        {"psnr_preview_vs_aif_db", metrics::psnr(aif, cap.preview, 1.0)},
        {"ssim_preview_vs_aif", metrics::ssim(luma(linear_to_srgb(aif)), luma(linear_to_srgb(cap.preview)))},
        {"awgn_sigma_dn", cfg.sensor.noise.awgn_sigma_dn},
        {"blur_seconds", cap.stats.blur_seconds}};
  }
  {  // (d) planes: kodim03 background at Psi = -3 with three textured rectangles at Psi 2, 5, 9
    Image aif = read_linear_rgb(kodak / "kodim03.png");
    Image psi(aif.width, aif.height, {"Psi"}, -3.0f);
    const struct {
      const char* src;
      Rect r;
      double psi;
    } planes[] = {{"kodim13.png", {60, 60, 300, 260}, 2}, {"kodim08.png", {260, 180, 520, 420}, 5},
                  {"kodim15.png", {480, 60, 720, 300}, 9}};
    nlohmann::json pj = nlohmann::json::array();
    for (const auto& pl : planes) {
      const Image tex = read_linear_rgb(kodak / pl.src);
      for (int y = pl.r.y0; y < pl.r.y1; ++y)
        for (int x = pl.r.x0; x < pl.r.x1; ++x) {
          for (int c = 0; c < 3; ++c) aif.at(x, y, c) = tex.at(x, y, c);
          psi.at(x, y) = static_cast<float>(pl.psi);
        }
      pj.push_back({{"source", pl.src}, {"rect_xyxy", {pl.r.x0, pl.r.y0, pl.r.x1, pl.r.y1}}, {"psi", pl.psi},
                    {"depth_m", optics.depth_from_psi(pl.psi)}});
    }
    const PsiMap m = psi_map_from_psi(cfg, psi);
    CaptureOptions co;
    co.imaging = occ;
    const Capture cap = simulate_capture(aif, m, psfs, psfs.optics().config().sensor, co, 7);
    write_image(out / "planes.png", reports::shrink(reports::side_by_side({linear_to_srgb(aif), reports::false_colour(psi, cfg.psi_min, cfg.psi_max, 16),
                                                           linear_to_srgb(cap.preview)}), 2));
    notes["planes"] = {{"background", {{"source", "kodim03.png"}, {"psi", -3}, {"depth_m", optics.depth_from_psi(-3)}}},
                       {"planes", pj},
                       {"occupied_bins", m.occupied_bins().size()},
                       {"blur_seconds", cap.stats.blur_seconds}};
  }
  write_text_atomic(out / "notes.json", notes.dump(1) + "\n");
  print_json(notes);
}
}  // namespace

void register_reproduce_imaging(CLI::App& reproduce) {
  auto out = std::make_shared<std::string>("reports/imaging");
  auto camera = std::make_shared<std::string>("thesis-kowa");
  auto* i = reproduce.add_subcommand("imaging", "Occlusion-edge, Kodak Psi = 8 and planes figures with notes.json");
  i->add_option("--out", *out, "Output folder")->capture_default_str();
  i->add_option("--camera", *camera, "Camera preset or file")->capture_default_str();
  i->callback([out, camera] { set_action([out, camera] { reproduce_imaging(*out, *camera); }); });
}

}  // namespace phasebench::cli
