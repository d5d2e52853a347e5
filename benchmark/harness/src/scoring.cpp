#include "phasebench/benchmark/scoring.h"

#include <algorithm>
#include <cmath>

#include "phasebench/core/image_io.h"
#include "phasebench/core/json_fields.h"
#include "phasebench/metrics/depth_metrics.h"
#include "phasebench/metrics/image_metrics.h"
#include "phasebench/metrics/texture.h"
#include "phasebench/simulate/psi_map.h"

namespace phasebench::bench {
namespace fs = std::filesystem;

Truth load_truth(const fs::path& dir) {
  Truth t;
  t.aif = read_image(dir / "aif.exr", ReadOptions{{"R", "G", "B"}});
  t.psi = read_scalar_map(dir / "psi.exr", {"Psi"});
  t.depth = read_scalar_map(dir / "depth.exr", {"Z"});
  if (fs::exists(dir / "valid.png")) t.valid = read_image(dir / "valid.png");
  t.textured = metrics::texture_mask(t.aif);
  t.edge_band = metrics::depth_edge_band(t.psi, kEdgeBandPx);
  if (fs::exists(dir / "meta.json")) {
    const nlohmann::json meta = load_json_file((dir / "meta.json").string());
    const std::string enc = meta.value("photo_encoding", std::string("srgb"));
    if (enc != "srgb" && enc != "values") throw Error(dir.string() + "/meta.json: unknown photo_encoding \"" + enc + "\"");
    t.score_on_values = enc == "values";
  }
  return t;
}


metrics::PsiClasses psi_classes(const simulate::CameraConfig& c) {
  metrics::PsiClasses k;
  k.first = std::ceil(c.psi_min);
  k.step = 1;
  k.count = std::max(1, int(std::floor(c.psi_max) - k.first) + 1);
  return k;
}

namespace {
bool any(const Image& m) {
  return std::any_of(m.data.begin(), m.data.end(), [](float v) { return v > 0.5f; });
}
// Pixels in `a` and (when given) in `b`.
Image both(const Image& a, const Image* b) {
  Image o = a;
  if (b)
    for (std::size_t i = 0; i < o.data.size(); ++i) o.data[i] = (a.data[i] > 0.5f && b->data[i] > 0.5f) ? 1.0f : 0.0f;
  return o;
}
Image inverted(const Image& m) {
  Image o = m;
  for (float& v : o.data) v = v > 0.5f ? 0.0f : 1.0f;
  return o;
}
double finite_or_nan(double v) { return std::isfinite(v) ? v : NAN; }
}  // namespace

Image display_rgb(const Image& rgb, bool on_values) {
  if (!on_values) return linear_to_srgb(rgb);
  Image v = rgb;
  for (float& x : v.data) x = std::clamp(x, 0.0f, 1.0f);
  return v;
}

bool spec_on_values(const nlohmann::json& spec) {
  return spec.is_object() && spec.value("photo_encoding", std::string("srgb")) == "values";
}

ItemScore score_restore(const Truth& t, const Image& rgb) {
  ItemScore s;
  // The all-in-focus truth is valid everywhere (valid.png marks depth truth only).
  const Image ref = t.score_on_values ? t.aif : linear_to_srgb(t.aif), test = t.score_on_values ? rgb : linear_to_srgb(rgb);
  const Image tex = t.textured, flat = inverted(t.textured);
  const Image edge = t.edge_band, interior = inverted(t.edge_band);
  s.metrics["psnr_db"] = finite_or_nan(metrics::psnr(ref, test, 1.0));
  if (ref.width >= 11 && ref.height >= 11) {
    const metrics::ColorSsim ss = metrics::ssim_color(ref, test);
    s.metrics["ssim"] = ss.mean_rgb;
    s.metrics["ssim_luma"] = ss.luma;
  } else {
    s.metrics["ssim"] = s.metrics["ssim_luma"] = NAN;
  }
  // MATLAB's ssim on the RGB array (a volume: the window spans the channels), the convention a
  // 2017 MATLAB evaluation gets by default; defined at any size.
  s.metrics["ssim_volume"] = metrics::ssim_volume(ref, test);
  s.metrics["psnr_textured_db"] = any(tex) ? finite_or_nan(metrics::psnr(ref, test, 1.0, &tex)) : NAN;
  s.metrics["psnr_textureless_db"] = any(flat) ? finite_or_nan(metrics::psnr(ref, test, 1.0, &flat)) : NAN;
  s.metrics["psnr_edge_db"] = any(edge) ? finite_or_nan(metrics::psnr(ref, test, 1.0, &edge)) : NAN;
  s.metrics["psnr_interior_db"] = any(interior) ? finite_or_nan(metrics::psnr(ref, test, 1.0, &interior)) : NAN;
  for (int y = 0; y < ref.height; ++y)
    for (int x = 0; x < ref.width; ++x) {
      const float ps = t.psi.at(x, y);
      if (!std::isfinite(ps)) continue;
      double se = 0;
      for (int c = 0; c < 3; ++c) se += std::pow(ref.at(x, y, c) - test.at(x, y, c), 2);
      const int bin = int(std::lround(ps));
      auto& b = s.by_psi[bin];
      b.first += se / 3;
      b.second += 1;
      if (t.edge_band.at(x, y) < 0.5f) {
        auto& bi = s.by_psi_interior[bin];
        bi.first += se / 3;
        bi.second += 1;
      }
    }
  return s;
}

ItemScore score_depth(const Truth& t, const Image& psi, const simulate::Optics& optics) {
  ItemScore s;
  const Image* valid = t.valid.empty() ? nullptr : &t.valid;
  const auto pe = metrics::psi_errors(psi, t.psi, valid);
  const auto de = metrics::depth_errors(simulate::depth_from_psi_image(optics, psi), t.depth, valid);
  const metrics::ConfusionMatrix cm = metrics::psi_confusion(psi, t.psi, psi_classes(optics.config()), valid);
  const Image tex = both(t.textured, valid), flat = both(inverted(t.textured), valid);
  s.metrics["mad_psi"] = pe.count ? pe.mad : NAN;
  s.metrics["mape_percent"] = de.count ? de.mape_percent : NAN;
  s.metrics["abs_rel"] = de.count ? de.abs_rel : NAN;
  s.metrics["rmse_m"] = de.count > de.at_infinity ? de.rmse_m : NAN;
  s.metrics["delta1"] = de.count ? de.delta[0] : NAN;
  s.metrics["top1"] = cm.total() ? cm.top1() : NAN;
  s.metrics["within1"] = cm.total() ? cm.within(1) : NAN;
  s.metrics["mad_psi_textured"] = any(tex) ? metrics::psi_errors(psi, t.psi, &tex).mad : NAN;
  s.metrics["mad_psi_textureless"] = any(flat) ? metrics::psi_errors(psi, t.psi, &flat).mad : NAN;
  const Image edge = both(t.edge_band, valid), interior = both(inverted(t.edge_band), valid);
  s.metrics["mad_psi_edge"] = any(edge) ? metrics::psi_errors(psi, t.psi, &edge).mad : NAN;
  s.metrics["mad_psi_interior"] = any(interior) ? metrics::psi_errors(psi, t.psi, &interior).mad : NAN;
  for (std::size_t k = 0; k < psi.data.size(); ++k) {
    if (valid && valid->data[k] <= 0.5f) continue;
    if (!std::isfinite(t.psi.data[k])) continue;
    const int bin = int(std::lround(t.psi.data[k]));
    const double err = std::abs(psi.data[k] - t.psi.data[k]);
    auto& b = s.by_psi[bin];
    b.first += err;
    b.second += 1;
    if (t.edge_band.data[k] < 0.5f) {
      auto& bi = s.by_psi_interior[bin];
      bi.first += err;
      bi.second += 1;
    }
  }
  s.confusion = cm;
  return s;
}

}  // namespace phasebench::bench
