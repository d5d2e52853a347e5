#include "phasebench/methods/fcn/evaluate.h"

#include <chrono>
#include <cmath>

#include "phasebench/core/atomic_file.h"
#include "phasebench/core/error.h"
#include "phasebench/core/image_io.h"
#include "phasebench/core/json_fields.h"
#include "phasebench/core/rng.h"
#include "phasebench/metrics/depth_metrics.h"
#include "phasebench/metrics/texture.h"
#include "phasebench/reports/panels.h"
#include "phasebench/reports/plot.h"
#include "phasebench/simulate/optics.h"
#include "phasebench/simulate/psi_map.h"

namespace phasebench::fcn {
namespace fs = std::filesystem;
using nlohmann::json;

json FcnEvaluation::to_json() const {
  json j = {{"pixels", pixels},
            {"top1", confusion.top1()},
            {"within1", confusion.within(1)},
            {"mad_psi_discrete", mad_discrete},
            {"mape_percent_discrete", mape_discrete},
            {"textureless_pixels", textureless_pixels},
            {"mad_psi_textureless", mad_textureless},
            {"mad_psi_textured", mad_textured},
            {"edge_pixels", edge_pixels},
            {"mad_psi_edge", mad_edge},
            {"mad_psi_interior", mad_interior},
            {"interior_textured_pixels", confusion_interior_textured.total()},
            {"top1_interior_textured", confusion_interior_textured.top1()},
            {"within1_interior_textured", confusion_interior_textured.within(1)},
            {"class_centre_pixels", confusion_class_centre.total()},
            {"top1_class_centre", confusion_class_centre.top1()},
            {"within1_class_centre", confusion_class_centre.within(1)},
            {"class_centre_interior_textured_pixels", confusion_class_centre_interior_textured.total()},
            {"top1_class_centre_interior_textured", confusion_class_centre_interior_textured.top1()},
            {"within1_class_centre_interior_textured", confusion_class_centre_interior_textured.within(1)},
            {"mad_psi_by_true_class", mad_by_class},
            {"seconds_per_mpixel", seconds_per_mpixel},
            {"shifts", shifts},
            {"prior", flat_prior ? "flat" : "training"}};
  if (mad_continuous >= 0) j.update({{"mad_psi_continuous", mad_continuous}, {"mape_percent_continuous", mape_continuous}});
  json per = json::array();
  for (const auto& it : items) per.push_back({{"id", it.id}, {"source", it.source}, {"pixels", it.pixels}, {"mad_psi", it.mad}});
  j["items"] = per;
  return j;
}

FcnEvaluation evaluate_fcn(DepthModel& m, const fs::path& dir, const std::string& split, int shifts) {
  const json man = load_json_file((dir / "manifest.json").string());
  const auto& cp = m.net->spec().class_psi;
  const int C = int(cp.size());
  const metrics::PsiClasses classes{cp.front(), (cp.back() - cp.front()) / double(C - 1), C};
  const simulate::Optics optics(m.camera);
  FcnEvaluation e;
  e.confusion = metrics::ConfusionMatrix(C);
  e.shifts = shifts;
  e.flat_prior = m.flat_prior;
  e.confusion_interior_textured = metrics::ConfusionMatrix(C);
  e.confusion_class_centre = metrics::ConfusionMatrix(C);
  e.confusion_class_centre_interior_textured = metrics::ConfusionMatrix(C);
  e.class_psi = cp;
  std::vector<double> cls_err(C, 0), cls_n(C, 0);
  double sd = 0, sc = 0, tl = 0, tx = 0, ed = 0, in = 0;
  double rel_d = 0, rel_c = 0;  // MAPE sums (metrics::depth_errors per image, weighted by its pixels)
  std::size_t nz = 0;
  double seconds = 0, mpix = 0;
  Rng rng(12345);
  for (const auto& it : man.at("items")) {
    if (split != "all" && it.at("split").get<std::string>() != split) continue;
    const fs::path d = dir / "items" / it.at("id").get<std::string>();
    const Image raw = read_image(d / "raw.png"), psi = read_image(d / "psi.exr"), depth = read_image(d / "depth.exr");
    const Image valid = fs::exists(d / "valid.png") ? read_image(d / "valid.png") : Image();
    const Image* vm = valid.empty() ? nullptr : &valid;
    const Image tex = fs::exists(d / "aif.exr") ? metrics::texture_mask(read_image(d / "aif.exr")) : Image();
    const Image edges = metrics::depth_edge_band(psi);
    const DepthEstimate disc = estimate_depth(m, raw, Output::Discrete, 0, shifts);
    DepthEstimate cont;
    if (m.continuous) cont = estimate_depth(m, raw, Output::Continuous, 0, shifts);
    seconds += disc.seconds;
    mpix += raw.width * double(raw.height) * 1e-6;
    const metrics::ConfusionMatrix cm = metrics::psi_confusion(disc.psi, psi, classes, vm);
    Image interior_textured(raw.width, raw.height, 1);  // valid, textured, outside the depth-edge band
    for (std::size_t i = 0; i < interior_textured.data.size(); ++i)
      interior_textured.data[i] = (!vm || valid.data[i] >= 0.5f) && (tex.empty() || tex.data[i] >= 0.5f) && edges.data[i] <= 0.5f ? 1.0f : 0.0f;
    const metrics::ConfusionMatrix cm_it = metrics::psi_confusion(disc.psi, psi, classes, &interior_textured);
    Image centre = metrics::class_centre_mask(psi, classes, 0.1), centre_it = centre;
    for (std::size_t i = 0; i < centre.data.size(); ++i) {
      if (vm && valid.data[i] < 0.5f) centre.data[i] = 0;
      centre_it.data[i] = centre.data[i] * interior_textured.data[i];
    }
    const metrics::ConfusionMatrix cm_c = metrics::psi_confusion(disc.psi, psi, classes, &centre);
    const metrics::ConfusionMatrix cm_cit = metrics::psi_confusion(disc.psi, psi, classes, &centre_it);
    for (int a = 0; a < C; ++a)
      for (int b = 0; b < C; ++b) {
        if (const auto n = cm.at(a, b)) e.confusion.add(a, b, n);
        if (const auto n = cm_it.at(a, b)) e.confusion_interior_textured.add(a, b, n);
        if (const auto n = cm_c.at(a, b)) e.confusion_class_centre.add(a, b, n);
        if (const auto n = cm_cit.at(a, b)) e.confusion_class_centre_interior_textured.add(a, b, n);
      }
    const auto dd = metrics::depth_errors(simulate::depth_from_psi_image(optics, disc.psi), depth, vm);
    rel_d += dd.abs_rel * double(dd.count);
    if (m.continuous) rel_c += metrics::depth_errors(simulate::depth_from_psi_image(optics, cont.psi), depth, vm).abs_rel * double(dd.count);
    nz += dd.count;
    FcnEvaluation::ItemScore score{it.at("id").get<std::string>(), it.value("source", std::string()), 0, 0};
    for (int y = 0; y < raw.height; ++y)
      for (int x = 0; x < raw.width; ++x) {
        const float t = psi.at(x, y);
        if (!std::isfinite(t) || (vm && valid.at(x, y) < 0.5f)) continue;
        const int tc = classes.of(t);
        const float pd = disc.psi.at(x, y);
        const float best = m.continuous ? cont.psi.at(x, y) : pd;
        const double err = std::fabs(best - t);
        sd += std::fabs(pd - t);
        if (m.continuous) sc += std::fabs(cont.psi.at(x, y) - t);
        cls_err[tc] += err;
        cls_n[tc] += 1;
        if (!tex.empty() && tex.at(x, y) < 0.5f) tl += err, ++e.textureless_pixels;
        else tx += err;
        if (edges.at(x, y) > 0.5f) ed += err, ++e.edge_pixels;
        else in += err;
        ++e.pixels;
        ++score.pixels;
        score.mad += err;
        if (rng.below(64) == 0) e.samples.push_back({t, best});
      }
    if (score.pixels) score.mad /= double(score.pixels);
    e.items.push_back(score);
  }
  if (e.pixels == 0) throw UsageError(dir.string() + ": no valid pixels in the " + split + " split");
  const double n = double(e.pixels);
  e.mad_discrete = sd / n;
  if (m.continuous) e.mad_continuous = sc / n;
  e.mape_discrete = nz ? 100 * rel_d / double(nz) : 0;
  if (m.continuous) e.mape_continuous = nz ? 100 * rel_c / double(nz) : 0;
  e.mad_textureless = e.textureless_pixels ? tl / double(e.textureless_pixels) : 0;
  e.mad_textured = e.pixels > e.textureless_pixels ? tx / double(e.pixels - e.textureless_pixels) : 0;
  e.mad_edge = e.edge_pixels ? ed / double(e.edge_pixels) : 0;
  e.mad_interior = e.pixels > e.edge_pixels ? in / double(e.pixels - e.edge_pixels) : 0;
  for (int c = 0; c < C; ++c) e.mad_by_class.push_back(cls_n[c] ? cls_err[c] / cls_n[c] : 0);
  e.seconds_per_mpixel = mpix > 0 ? seconds / mpix : 0;
  return e;
}

std::vector<double> mape_against_focus(const FcnEvaluation& e, const simulate::CameraConfig& camera, const std::vector<double>& focus_m) {
  std::vector<double> out;
  for (double f : focus_m) {
    simulate::CameraConfig c = camera;
    c.focus_distance_m = f;
    const simulate::Optics o(c);
    double s = 0;
    std::size_t n = 0;
    for (auto [t, est] : e.samples) {
      const double zt = o.depth_from_psi(t), ze = o.depth_from_psi(est);
      if (!std::isfinite(zt) || !std::isfinite(ze)) continue;
      s += std::fabs(ze - zt) / zt;
      ++n;
    }
    out.push_back(n ? 100 * s / double(n) : 0);
  }
  return out;
}

void write_evaluation(const FcnEvaluation& e, const simulate::CameraConfig& camera, const fs::path& dir, const std::string& title) {
  fs::create_directories(dir);
  const int C = e.confusion.classes();
  const std::vector<double> norm = e.confusion.normalized();
  json cj = {{"rows_true_columns_predicted", json::array()}};
  Image img(C, C, {"v"});
  for (int t = 0; t < C; ++t) {
    json row = json::array();
    for (int p = 0; p < C; ++p) row.push_back(e.confusion.at(t, p)), img.at(p, t) = float(norm[std::size_t(t) * C + p]);
    cj["rows_true_columns_predicted"].push_back(row);
  }
  write_text_atomic(dir / "confusion.json", cj.dump(1) + "\n");
  // 24 px per cell, colour bar: 0 (dark) ... 1 (bright).
  Image big(C * 24, C * 24, {"v"});
  for (int y = 0; y < big.height; ++y)
    for (int x = 0; x < big.width; ++x) big.at(x, y) = img.at(x / 24, y / 24);
  write_image(dir / "confusion.png", reports::false_colour(big, 0, 1, 12));
  json ev = e.to_json();
  std::vector<double> focus;
  for (int i = 1; i <= 20; ++i) focus.push_back(0.1 * i);
  const std::vector<double> mape = mape_against_focus(e, camera, focus);
  ev["fig52"] = {{"aperture_mm", camera.aperture_diameter_mm()}, {"focus_m", focus}, {"mape_percent", mape}};
  write_text_atomic(dir / "evaluation.json", ev.dump(1) + "\n");
  if (!reports::gnuplot_available()) return;
  {
    reports::LinePlot p;
    p.title = title + ": MAD in Psi against the true Psi";
    p.xlabel = "true Psi (class)";
    p.ylabel = "mean |Psi error|";
    reports::Series s{"all pixels", {}, {}, "linespoints"};
    for (int c = 0; c < C; ++c) s.x.push_back(e.class_psi[c]), s.y.push_back(e.mad_by_class[c]);
    p.series = {s};
    reports::write_plot(p, dir / "error_vs_psi.svg", false);
  }
  {
    reports::LinePlot p;
    p.title = title + ": MAPE against focus distance (Fig. 52, aperture " + format_number(camera.aperture_diameter_mm()) + " mm)";
    p.xlabel = "focus distance (m)";
    p.ylabel = "MAPE (%)";
    p.series = {reports::Series{"our Psi errors", focus, mape, "linespoints"}};
    reports::write_plot(p, dir / "mape_vs_focus.svg", false);
  }
}

}  // namespace phasebench::fcn
