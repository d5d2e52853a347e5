// report.html: what a reader looks for first (per dataset: error against time with the Pareto
// front, and the leading methods with their intervals), then the full tables, plots and pictures.
#include <fstream>
#include <sstream>

#include "phasebench/benchmark/report.h"
#include "phasebench/core/atomic_file.h"
#include "report_common.h"

namespace phasebench::bench {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {
std::string escape(const std::string& s) {
  std::string o;
  for (char c : s) o += c == '<' ? "&lt;" : c == '>' ? "&gt;" : c == '&' ? "&amp;" : c == '"' ? "&quot;" : std::string(1, c);
  return o;
}

void table(std::ostringstream& h, const Group& g, const json& lb) {
  const bool restore = g.task == "restore";
  h << "<table>\n<tr><th>rank</th><th>method</th><th>told Ψ</th>";
  if (restore)
    h << "<th>PSNR dB [95 % CI]</th><th>SSIM</th><th>PSNR textured / textureless</th>";
  else
    h << "<th>MAD Ψ [95 % CI]</th><th>MAPE %</th><th>AbsRel</th><th>δ1</th><th>top-1</th><th>±1</th>";
  h << "<th>s / MP</th><th>rank speed</th><th>Pareto</th><th>failed</th></tr>\n";
  for (const json* e : g.entries) {
    const json& j = *e;
    h << "<tr><td>" << j["rank_error"] << "</td><td>" << escape(j["method"].get<std::string>()) << "</td><td>"
      << (j["description"].value("told_psi", false) ? "yes" : "") << "</td>";
    if (restore)
      h << "<td>" << with_ci(j, "psnr_db", 2) << "</td><td>" << mean_of(j, "ssim", 3) << "</td><td>" << mean_of(j, "psnr_textured_db", 2)
        << " / " << mean_of(j, "psnr_textureless_db", 2) << "</td>";
    else
      h << "<td>" << with_ci(j, "mad_psi", 2) << "</td><td>" << mean_of(j, "mape_percent", 1) << "</td><td>" << mean_of(j, "abs_rel", 3)
        << "</td><td>" << mean_of(j, "delta1", 3) << "</td><td>" << mean_of(j, "top1", 3) << "</td><td>" << mean_of(j, "within1", 3) << "</td>";
    h << "<td>" << fmt(j["seconds_per_megapixel"].value("mean", NAN), 3) << "</td><td>" << j["rank_speed"] << "</td><td>"
      << (j["pareto"].get<bool>() ? "★" : "") << "</td><td>" << j["failed_items"] << "</td></tr>\n";
  }
  for (const json* r : references(lb, g)) {
    auto v = [&](const char* k, int prec) { return r->contains(k) ? fmt((*r)[k].get<double>(), prec) : std::string("–"); };
    h << "<tr class=\"ref\"><td>ref.</td><td>" << escape((*r)["method"].get<std::string>()) << " (" << escape((*r)["source"].get<std::string>())
      << ")</td><td></td>";
    if (restore)
      h << "<td>" << v("psnr_db", 2) << "</td><td>" << v("ssim", 3) << "</td><td></td><td>"
        << (r->contains("seconds_per_image") ? v("seconds_per_image", 2) + " s/image" : std::string()) << "</td><td></td><td></td><td></td></tr>\n";
    else
      h << "<td>" << v("mad_psi", 2) << "</td><td></td><td></td><td></td><td>" << v("top1", 3) << "</td><td>" << v("within1", 3)
        << "</td><td></td><td></td><td></td><td></td></tr>\n";
  }
  h << "</table>\n";
}
}  // namespace

void write_html(const json& lb, const Figures& figures, const std::vector<std::string>& confusion, const std::vector<std::string>& samples,
                const fs::path& out) {
  const json& prov = lb["provenance"];
  const std::string name = lb["suite"].value("name", std::string("suite"));
  std::ostringstream h;
  h << "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>phasebench: " << escape(name)
    << "</title>\n<style>body{font-family:sans-serif;max-width:1200px;margin:2em auto;color:#222}"
       "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #ccc;padding:3px 8px;font-size:14px}"
       "tr.ref td{color:#666;font-style:italic}img{max-width:100%;margin:0.5em 0;border:1px solid #eee}"
       ".lead{display:flex;gap:1.5em;align-items:flex-start}.lead img{max-width:60%}.lead ol{font-size:15px}</style></head><body>\n";
  h << "<h1>phasebench leaderboard: " << escape(name) << "</h1>\n";
  h << "<p>Commit <code>" << escape(prov["commit"].get<std::string>()) << "</code>" << (prov["dirty"].get<bool>() ? " (dirty tree)" : "")
    << ", " << escape(prov["machine"]["cpu"].get<std::string>()) << ", " << prov["machine"]["cores"] << " cores, " << prov["threads"]
    << " threads, " << escape(prov["date_utc"].get<std::string>()) << ". Time: median of " << lb["timing"]["repetitions"]
    << " repetitions after " << lb["timing"]["warmup"] << " warm-up run(s), per megapixel. Errors: mean [95 % bootstrap CI] over the items.</p>\n";
  const auto gs = groups(lb);
  // First what a reader looks for: per dataset, error against time and the leading methods.
  h << "<h2>At a glance</h2>\n";
  for (const Group& g : gs) {
    const bool restore = g.task == "restore";
    h << "<h3>" << escape(g.dataset) << " — " << (restore ? "restoration (PSNR, higher is better)" : "depth (MAD in Ψ, lower is better)")
      << "</h3>\n<div class=\"lead\">";
    if (auto it = figures.error_vs_time.find(g.key()); it != figures.error_vs_time.end())
      h << "<img class=\"plot\" src=\"" << it->second << "\" alt=\"" << it->second << "\">";
    h << "<ol>";
    for (std::size_t i = 0; i < g.entries.size() && i < 3; ++i) {
      const json& j = *g.entries[i];
      h << "<li><b>" << escape(j["method"].get<std::string>()) << "</b>" << (j["description"].value("told_psi", false) ? " (told Ψ)" : "")
        << ": " << with_ci(j, restore ? "psnr_db" : "mad_psi", 2) << (restore ? " dB" : "") << ", "
        << fmt(j["seconds_per_megapixel"].value("mean", NAN), 3) << " s/MP" << (j["pareto"].get<bool>() ? " ★" : "") << "</li>";
    }
    h << "</ol></div>\n";
  }
  h << "<h2>Full tables</h2>\n<p>★: on the Pareto front (no other method both at least as accurate and as fast). Reference rows "
       "(italic) are published numbers, not measured here.</p>\n";
  for (const Group& g : gs) {
    h << "<h3>" << escape(g.dataset) << " — " << (g.task == "restore" ? "restoration" : "depth") << "</h3>\n";
    table(h, g, lb);
  }
  if (!lb["skipped"].empty()) {
    h << "<p>Not scored (the method cannot read that camera's images):</p><ul>\n";
    for (const auto& k : lb["skipped"])
      h << "<li>" << escape(k["method"].get<std::string>()) << " on " << escape(k["dataset"].get<std::string>()) << ": "
        << escape(k["reason"].get<std::string>()) << "</li>\n";
    h << "</ul>\n";
  }
  h << "<h2>Error against the true Ψ</h2>\n";
  for (const auto& [k, f] : figures.error_vs_psi) h << "<div><img class=\"plot\" src=\"" << f << "\" alt=\"" << f << "\"></div>\n";
  if (!confusion.empty()) {
    h << "<h2>Confusion matrices (rows: true Ψ class, columns: estimated; each row sums to 1; cf. Fig. 50)</h2>\n";
    for (const auto& f : confusion)
      h << "<div style=\"display:inline-block;margin:6px\"><p>" << escape(fs::path(f).stem().string()) << "</p><img src=\"" << f << "\"></div>\n";
  }
  h << "<h2>Samples (truth first, then each method in suite order)</h2>\n";
  for (const auto& f : samples) h << "<div><p>" << escape(fs::path(f).filename().string()) << "</p><img src=\"" << f << "\"></div>\n";
  // A self-check a headless browser (tests) or a reader's console can see: every picture decoded.
  h << "<script>window.addEventListener('load', function () {\n"
       "  var imgs = document.images, bad = [];\n"
       "  for (var i = 0; i < imgs.length; ++i) if (!imgs[i].complete || imgs[i].naturalWidth === 0) bad.push(imgs[i].src);\n"
       "  bad.forEach(function (s) { console.error('report: picture did not load: ' + s); });\n"
       "  document.body.setAttribute('data-pictures', imgs.length + ' total, ' + bad.length + ' broken');\n"
       "});</script>\n</body></html>\n";
  write_text_atomic(out / "report.html", h.str());
}

}  // namespace phasebench::bench
