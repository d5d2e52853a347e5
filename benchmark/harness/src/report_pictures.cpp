// Plots (gnuplot SVG) and pictures (PNG) of a leaderboard and its run.
#include <algorithm>
#include <cmath>

#include "phasebench/benchmark/report.h"
#include "phasebench/benchmark/scoring.h"
#include "phasebench/core/image_io.h"
#include "phasebench/reports/panels.h"
#include "phasebench/reports/plot.h"
#include "report_common.h"

namespace phasebench::bench {
namespace fs = std::filesystem;
using nlohmann::json;

Figures write_plots(const json& lb, const fs::path& out) {
  Figures f;
  if (!reports::gnuplot_available()) return f;
  for (const Group& g : groups(lb)) {
    const bool restore = g.task == "restore";
    const std::string metric = restore ? "psnr_db" : "mad_psi";
    reports::LinePlot p{g.dataset + ": " + (restore ? "PSNR (dB)" : "MAD (Psi)") + " against time", "seconds per megapixel",
                        restore ? "PSNR dB (higher is better)" : "MAD Psi (lower is better)", {}, 0, 0};
    std::vector<std::pair<double, double>> front;
    for (const json* e : g.entries) {
      const double t = (*e)["seconds_per_megapixel"].value("mean", NAN);
      const double err = (*e)["metrics"].value(metric, json::object()).value("mean", NAN);
      if (!std::isfinite(err) || !std::isfinite(t)) continue;
      p.series.push_back({(*e)["method"].get<std::string>(), {t}, {err}, "points"});
      if ((*e)["pareto"].get<bool>()) front.push_back({t, err});
    }
    std::sort(front.begin(), front.end());
    if (front.size() > 1) {
      reports::Series s{"Pareto front", {}, {}, "lines"};
      for (auto& [x, y] : front) s.x.push_back(x), s.y.push_back(y);
      p.series.push_back(s);
    }
    const std::string stem = g.dataset + (restore ? "_restore" : "_depth");
    if (p.series.empty()) continue;
    reports::write_plot(p, out / (stem + "_error_vs_time.svg"), false);
    f.error_vs_time[g.key()] = stem + "_error_vs_time.svg";
    reports::LinePlot q{g.dataset + ": " + (restore ? "PSNR" : "MAD") + " against true Psi (cf. Fig. 52)", "Psi",
                        restore ? "PSNR dB" : "MAD Psi", {}, 0, 0};
    for (const json* e : g.entries) {
      reports::Series s{(*e)["method"].get<std::string>(), {}, {}, "linespoints"};
      for (const auto& b : (*e)["by_psi"]) {
        const double v = b[metric].is_number() ? b[metric].get<double>() : NAN;
        if (std::isfinite(v)) s.x.push_back(b["psi"].get<double>()), s.y.push_back(v);
      }
      if (s.x.size() > 1) q.series.push_back(s);
    }
    if (!q.series.empty()) {
      reports::write_plot(q, out / (stem + "_error_vs_psi.svg"), false);
      f.error_vs_psi[g.key()] = stem + "_error_vs_psi.svg";
    }
  }
  return f;
}

std::vector<std::string> write_confusion_pictures(const json& lb, const fs::path& out) {
  fs::remove_all(out / "confusion");  // no stale pictures from an earlier run into this report
  std::vector<std::string> files;
  for (const auto& e : lb["entries"]) {
    if (!e.contains("confusion")) continue;
    const auto& rows = e["confusion"]["rows_true_columns_estimated"];
    const int n = int(rows.size());
    if (n < 2) continue;
    // Row-normalised, 12 px per cell (rows: true Psi, columns: estimated).
    Image cm(n * 12, n * 12, {"v"});
    for (int t = 0; t < n; ++t) {
      std::uint64_t sum = 0;
      for (const auto& v : rows[t]) sum += v.get<std::uint64_t>();
      for (int q = 0; q < n; ++q) {
        const float v = sum ? float(double(rows[t][q].get<std::uint64_t>()) / double(sum)) : 0.f;
        for (int y = 0; y < 12; ++y)
          for (int x = 0; x < 12; ++x) cm.at(q * 12 + x, t * 12 + y) = v;
      }
    }
    fs::create_directories(out / "confusion");
    const std::string f = "confusion/" + e["dataset"].get<std::string>() + "_" + e["method"].get<std::string>() + ".png";
    write_image(out / f, reports::false_colour(cm, 0, 1, 10));
    files.push_back(f);
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::vector<std::string> write_sample_pictures(const RunResult& run, const fs::path& out) {
  fs::create_directories(out / "samples");
  std::vector<std::string> files;
  for (const Sample& s : run.samples) {
    const DatasetInfo* d = nullptr;
    for (const auto& x : run.datasets)
      if (x.name == s.dataset) d = &x;
    if (!d) continue;
    const auto& cam = d->camera;
    const bool values = spec_on_values(d->spec);
    std::vector<Image> rp{display_rgb(s.truth_rgb, values)}, dp{reports::false_colour(s.truth_psi, cam.psi_min, cam.psi_max, 10)};
    for (const auto& [m, img] : s.outputs) {
      if (img.channels == 3)
        rp.push_back(display_rgb(img, values));
      else
        dp.push_back(reports::false_colour(img, cam.psi_min, cam.psi_max, 10));
    }
    const std::string stem = "samples/" + s.dataset + "_" + s.item;
    // Montages wider than 2000 px are halved so a committed report stays small.
    auto fit = [](const Image& m) { return m.width > 2000 ? reports::shrink(m, 2) : m; };
    if (rp.size() > 1) write_image(out / (stem + "_restore.png"), fit(reports::side_by_side(rp))), files.push_back(stem + "_restore.png");
    if (dp.size() > 1) write_image(out / (stem + "_depth.png"), fit(reports::side_by_side(dp))), files.push_back(stem + "_depth.png");
  }
  return files;
}

}  // namespace phasebench::bench
