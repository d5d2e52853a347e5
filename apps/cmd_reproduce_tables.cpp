// reproduce sparse / reproduce lista: Table 2 and the Fig. 36 strips as suites of the leaderboard
// harness (configs/suites/reproduce-*.json), then table2.md, notes.json and the figures' panels
// written from its leaderboard and saved outputs. The numbers are the harness's, nothing is scored
// twice. Every dataset of the suite but the strips is a Table-2 condition (one table each); the first
// is the primary one (thesis-table2, the sampling that reproduces the thesis's raw row), the others
// are kept beside it (thesis-kowa).
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "cli_common.h"
#include "phasebench/benchmark/harness.h"
#include "phasebench/benchmark/scoring.h"
#include "phasebench/core/atomic_file.h"
#include "phasebench/core/error.h"
#include "phasebench/core/image_io.h"
#include "phasebench/core/json_fields.h"
#include "phasebench/reports/panels.h"

namespace phasebench::cli {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {
constexpr const char* kStripsSet = "kodak-strips";

std::string num(const json& metrics, const std::string& k, int prec, bool ci = false) {
  if (!metrics.contains(k) || !metrics[k].contains("mean")) return "–";
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(prec);
  o << metrics[k]["mean"].get<double>();
  if (ci) o << " [" << metrics[k]["ci95"][0].get<double>() << ", " << metrics[k]["ci95"][1].get<double>() << "]";
  return o.str();
}

// Seconds rounded to 3 decimals (not cut: 0.4915 s is 0.492).
std::string fixed3(double v) {
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(3);
  o << v;
  return o.str();
}

// The panels of the figures from the saved outputs: a crop of kodim05 and the strips side by side.
// The primary condition's crop is table2_kodim05.png, another condition's table2_kodim05_<camera>.png.
void write_panels(const json& lb, const fs::path& out, const std::vector<std::string>& restore_methods, const std::string& primary) {
  for (const auto& d : lb["datasets"]) {
    const std::string ds = d["name"];
    const fs::path dir = d["dir"].get<std::string>();
    if (!fs::exists(out / "outputs" / ds)) continue;  // --limit left the figure's item out
    const bool values = bench::spec_on_values(d.value("spec", json()));
    for (const auto& item : fs::directory_iterator(out / "outputs" / ds)) {
      const Image aif = bench::display_rgb(read_image(dir / "items" / item.path().filename() / "aif.exr", ReadOptions{{"R", "G", "B"}}), values);
      std::vector<Image> panels{aif};
      for (const auto& m : restore_methods)
        if (fs::exists(item.path() / (m + ".png"))) panels.push_back(read_image(item.path() / (m + ".png")));
      if (ds != kStripsSet) {
        for (auto& p : panels) p = crop(p, 200, 120, 320, 240);  // the README's crop of kodim05
        // Named by the dataset: two conditions can share a camera (thesis-kowa in light and in values).
        const std::string name = ds == primary ? "table2_kodim05.png" : "table2_kodim05_" + ds + ".png";
        write_image(out / name, reports::side_by_side(panels));
      } else {
        write_image(out / "fig36_strips_restore.png", reports::shrink(reports::side_by_side(panels), 2));
        if (fs::exists(item.path() / "sparse-depth.exr")) {
          const Image truth = read_image(dir / "items" / item.path().filename() / "psi.exr");
          write_image(out / "fig36_strips_depth.png",
                      reports::shrink(reports::side_by_side({reports::false_colour(truth, -4, 10, 16),
                                                             reports::false_colour(read_image(item.path() / "sparse-depth.exr"), -4, 10, 16)}),
                                      2));
        }
      }
    }
  }
}

void reproduce(const std::string& what, const fs::path& suite_file, const fs::path& out, int limit) {
  bench::Suite suite = bench::load_suite(suite_file);
  std::vector<std::string> table2_sets;  // suite order: the first is the primary condition
  for (auto& d : suite.datasets)
    if (d.name() != kStripsSet) {
      table2_sets.push_back(d.name());
      if (limit > 0) d.limit = limit;
    }
  if (table2_sets.empty()) config_fail("suite.datasets", "needs at least one Table-2 dataset besides " + std::string(kStripsSet));
  const bench::RunSummary s = bench::run_suite(suite, out);
  const json lb = load_json_file((out / "leaderboard.json").string());
  std::vector<std::string> order, restore_methods;
  for (const auto& m : suite.methods) order.push_back(m.value("id", m["method"].get<std::string>()));
  auto entry = [&](const std::string& ds, const std::string& id) -> const json* {
    for (const auto& e : lb["entries"])
      if (e["dataset"] == ds && e["method"] == id) return &e;
    return nullptr;
  };
  auto dataset = [&](const std::string& name) -> const json* {
    for (const auto& d : lb["datasets"])
      if (d["name"] == name) return &d;
    return nullptr;
  };
  std::ostringstream md;
  json by_dataset = json::object();
  for (const std::string& set : table2_sets) {
    const json* cam = dataset(set);
    const std::string camera = cam ? (*cam)["camera"].get<std::string>() : "?";
    const int items = cam ? (*cam)["items"].get<int>() : 0;
    const bool values = cam && bench::spec_on_values((*cam).value("spec", json()));
    const std::string space = values ? ", the photographs' values imaged as intensities and scored on the values" : "";
    md << (set == table2_sets.front() ? "" : "\n") << "### Table 2 on " << camera << space
       << (set == table2_sets.front() ? " (the Table-2 condition)" : " (kept beside it)")
       << "\n\n| method (" << set << ": " << items << (items == 1 ? " Kodak image" : " Kodak images") << ", Psi = 8, " << camera
       << ", AWGN 3 DN, stride 2; `phasebench reproduce " << what << "`) | PSNR dB [95 % CI] | SSIM (RGB) | SSIM (luma) | SSIM (MATLAB, RGB volume) | s / image |\n|---|---|---|---|---|---|\n";
    json table = json::object();
    for (const auto& id : order) {
      const json* e = entry(set, id);
      if (!e || (*e)["task"] != "restore") continue;
      if (std::find(restore_methods.begin(), restore_methods.end(), id) == restore_methods.end()) restore_methods.push_back(id);
      const json& m = (*e)["metrics"];
      const double s_mp = (*e)["seconds_per_megapixel"].value("mean", NAN), s_img = s_mp * 768 * 512 / 1e6;
      md << "| " << id << ((*e)["description"].value("told_psi", false) ? " (told Psi)" : "") << " | " << num(m, "psnr_db", 2, true) << " | "
         << num(m, "ssim", 3) << " | " << num(m, "ssim_luma", 3) << " | " << num(m, "ssim_volume", 3) << " | " << (id == "raw-demosaiced" ? std::string() : fixed3(s_img))
         << " |\n";
      table[id] = {{"psnr_db", m["psnr_db"]}, {"ssim", m["ssim"]}, {"ssim_luma", m.value("ssim_luma", json())},
                   {"ssim_volume", m.value("ssim_volume", json())}, {"seconds_per_image", s_img},
                   {"description", (*e)["description"]}};
    }
    for (const auto& r : suite.references)
      if (r["dataset"] == set)
        md << "| thesis: " << r["method"].get<std::string>() << " | " << r.value("psnr_db", 0.0) << " | " << r.value("ssim", 0.0) << " | | | "
           << (r.contains("seconds_per_image") ? fixed3(r["seconds_per_image"].get<double>()) : std::string()) << " |\n";
    by_dataset[set] = {{"camera", camera}, {"photo_encoding", values ? "values" : "srgb"}, {"items", cam ? (*cam)["items"] : json()}, {"rows", table}};
  }
  json strips = json::object();
  // Fig. 36: per strip (interior, 16 px from every depth edge), each method.
  const json* strips_set = dataset(kStripsSet);
  const std::string strips_camera = strips_set ? (*strips_set)["camera"].get<std::string>() : "?";
  md << "\n### Fig. 36 strips on " << strips_camera << "\n\n" << kStripsSet << ": Psi 0 / 2 / 4 / 6 / 8 from kodim01, 08, 13, 14, 15; interiors, "
     << 16 << " px from the strip borders.\n\n| method | whole frame | per strip |\n|---|---|---|\n";
  for (const auto& id : order) {
    const json* e = entry(kStripsSet, id);
    if (!e) continue;
    const bool restore = (*e)["task"] == "restore";
    const std::string key = restore ? "psnr_db" : "mad_psi";
    std::string per;
    json bins = json::array();
    for (const auto& b : (*e)["by_psi_interior"]) {
      std::ostringstream v;
      v.setf(std::ios::fixed);
      v.precision(2);
      v << (b[key].is_number() ? b[key].get<double>() : NAN);
      per += (per.empty() ? "" : " / ") + v.str();
      bins.push_back({{"psi", b["psi"]}, {key, b[key]}});
    }
    md << "| " << id << " | " << num((*e)["metrics"], key, 2) << (restore ? " dB" : " Psi (MAD)") << " | " << per << " |\n";
    strips[id] = {{"whole", (*e)["metrics"][key]}, {"per_strip_interior", bins}};
  }
  write_text_atomic(out / "table2.md", md.str());
  write_text_atomic(out / "notes.json", json{{"suite", suite_file.string()},
                                             {"scores", "sRGB in [0,1] (a set with photo_encoding values: the values themselves): PSNR with range 1; SSIM Wang 2004, mean over R, G, B, and on luma; ssim_volume: MATLAB's ssim on the RGB array (a 3-D window across the channels)"},
                                             {"table2_camera", by_dataset[table2_sets.front()]["camera"]},
                                             {"table2", by_dataset[table2_sets.front()]["rows"]},
                                             {"table2_by_dataset", by_dataset},
                                             {"fig36_strips", strips},
                                             {"thesis", suite.references},
                                             {"provenance", lb["provenance"]}}
                                            .dump(1) + "\n");
  write_panels(lb, out, restore_methods, table2_sets.front());
  fs::remove_all(out / "outputs");
  print_json({{"out", out.string()}, {"table2", by_dataset}, {"items_scored", s.items_scored}, {"items_failed", s.items_failed}});
}
}  // namespace

void register_reproduce_tables(CLI::App& reproduce_cmd) {
  for (const char* what : {"sparse", "lista"}) {
    struct A {
      std::string suite, out;
      int limit = 0;
    };
    auto a = std::make_shared<A>();
    a->suite = std::string("configs/suites/reproduce-") + what + ".json";
    a->out = std::string("reports/") + what;
    auto* s = reproduce_cmd.add_subcommand(what, std::string("Table 2 with the ") + (std::string(what) == "sparse" ? "sparse methods" : "LISTA models") +
                                                     " and the Fig. 36 strips (the suite " + a->suite + ")");
    s->add_option("--suite", a->suite, "Suite to run")->capture_default_str();
    s->add_option("--out", a->out, "Output folder (leaderboard, table2.md, notes.json, panels)")->capture_default_str();
    s->add_option("--limit", a->limit, "Only the first N Kodak images (0: all)")->capture_default_str()->check(CLI::Range(0, 1000));
    s->callback([a, what] { set_action([a, what] { reproduce(what, a->suite, a->out, a->limit); }); });
  }
}

}  // namespace phasebench::cli
