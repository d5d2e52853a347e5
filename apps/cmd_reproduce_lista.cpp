// phasebench reproduce lista: Table 2 extended (raw input, OMP, LISTA T = 4 and T = 8, uniform-Psi
// and blind training, float and the FPGA's fixed point) on the Kodak images, all held out from
// training, at Psi = 8 (thesis-kowa, stride 2); and blind LISTA on the Fig. 36-style planes scene
// with per-plane PSNR against OMP. The captures are the same as `reproduce sparse` (same seeds), so
// the raw and OMP rows agree with reports/sparse.
#include <spdlog/spdlog.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>

#include "cli_common.h"
#include "phasebench/core/atomic_file.h"
#include "phasebench/core/error.h"
#include "phasebench/core/image_io.h"
#include "phasebench/core/parallel.h"
#include "phasebench/core/progress.h"
#include "phasebench/core/rng.h"
#include "phasebench/methods/lista/fixed_point.h"
#include "phasebench/methods/lista/restore.h"
#include "phasebench/methods/sparse/edof.h"
#include "phasebench/reports/panels.h"
#include "phasebench/simulate/capture.h"
#include "phasebench/simulate/dataset.h"

namespace phasebench::cli {
namespace fs = std::filesystem;
using namespace simulate;

namespace {
struct Row {
  std::string id, label;
  Scores sum;
  double seconds = 0;
  int n = 0;
  void add(const Scores& s, double t) {
    sum.psnr += s.psnr, sum.ssim += s.ssim, sum.ssim_luma += s.ssim_luma, seconds += t, ++n;
  }
  Scores mean() const { return n ? Scores{sum.psnr / n, sum.ssim / n, sum.ssim_luma / n} : Scores{}; }
};

struct Model {
  std::string name;
  lista::Network net;
};

void reproduce_lista(const fs::path& out, const std::string& camera, const fs::path& models_dir,
                     const std::vector<std::string>& names, int limit, bool with_omp) {
  fs::create_directories(out);
  const CameraConfig cfg = load_camera(camera);
  const Optics optics(cfg);
  PsfCache psfs(optics);
  std::vector<Model> models;
  for (const auto& n : names) {
    const fs::path d = models_dir / n;
    if (!fs::exists(d / "network.json")) {
      spdlog::warn("reproduce lista: no model {} (skipped)", d.string());
      continue;
    }
    models.push_back({n, lista::load_network(d)});
  }
  if (models.empty()) throw UsageError("reproduce lista: none of the models exists under " + models_dir.string());
  std::unique_ptr<sparse::MultiFocusDictionary> blind;
  sparse::EdofOptions eo;
  eo.noise_sigma_dn = cfg.sensor.noise.awgn_sigma_dn;
  if (with_omp) {
    const sparse::Dictionary sharp = sparse::load_dictionary(sparse::default_dictionary_dir());
    sparse::MultiFocusOptions mo;
    mo.context = sparse::context_from_dictionary(sharp);
    blind = std::make_unique<sparse::MultiFocusDictionary>(sharp, optics, mo);
  }
  lista::RestoreOptions ro;
  std::vector<Row> rows{{"raw", "raw input, demosaiced", {}, 0, 0}};
  if (with_omp) rows.push_back({"omp_blind", "OMP blind, Psi {0, 4, 8}", {}, 0, 0});
  for (const auto& m : models) {
    rows.push_back({m.name, "LISTA " + m.name + " (T = " + std::to_string(m.net.layers()) + ", K = " +
                                std::to_string(m.net.code_size()) + ")", {}, 0, 0});
    rows.push_back({m.name + "-fixed", "LISTA " + m.name + ", 16-bit fixed point", {}, 0, 0});
  }
  nlohmann::json per_image = nlohmann::json::array(), fixed_formats;
  auto files = list_images(shared_data_dir() / "kodak");
  if (limit > 0 && static_cast<int>(files.size()) > limit) files.resize(std::size_t(limit));
  Progress progress("Table 2 + LISTA (Kodak, Psi = 8)", files.size());
  for (std::size_t i = 0; i < files.size(); ++i) {
    const Image aif = read_linear_rgb(files[i]);
    const PsiMap map = constant_psi_map(cfg, aif.width, aif.height, 8);
    const Capture cap = simulate_capture(aif, map, psfs, cfg.sensor, CaptureOptions{}, derive_seed(globals().seed, i));  // as reproduce sparse
    nlohmann::json row = {{"image", files[i].filename().string()}};
    std::size_t r = 0;
    auto put = [&](const Image& img, double secs) {
      const Scores s = score_srgb(aif, img);
      rows[r].add(s, secs);
      row[rows[r].id] = to_json(s);
      row[rows[r].id]["seconds"] = secs;
      ++r;
    };
    put(cap.preview, 0);
    Image omp_img;
    if (with_omp) {
      sparse::EdofStats st;
      omp_img = sparse::restore_edof(cap.raw, *blind, eo, &st);
      put(omp_img, st.seconds);
    }
    Image first_lista;
    for (const auto& m : models) {
      lista::RestoreStats st;
      const Image f = lista::restore_lista(cap.raw, m.net, cfg.sensor.cfa, ro, &st);
      put(f, st.seconds);
      if (first_lista.data.empty()) first_lista = f;
      const lista::FixedPointNetwork q(m.net, lista::calibration_patches(cap.raw, m.net.patch, cfg.sensor.cfa));
      const auto t0 = std::chrono::steady_clock::now();
      const Image fx = lista::restore_lista(cap.raw, m.net, cfg.sensor.cfa, ro, nullptr,
                                            [&](const Eigen::MatrixXf& y) { return q.forward(y); });
      put(fx, seconds_since(t0));
      if (i == 0) fixed_formats[m.name] = q.describe();
    }
    per_image.push_back(row);
    if (files[i].filename() == "kodim05.png") {
      const int x0 = 200, y0 = 120, w = 320, h = 240;
      std::vector<Image> panels{linear_to_srgb(crop(aif, x0, y0, w, h)), linear_to_srgb(crop(cap.preview, x0, y0, w, h))};
      if (with_omp) panels.push_back(linear_to_srgb(crop(omp_img, x0, y0, w, h)));
      panels.push_back(linear_to_srgb(crop(first_lista, x0, y0, w, h)));
      write_image(out / "table2_lista_kodim05.png", reports::side_by_side(panels));
    }
    progress.tick();
  }
  progress.finish();
  nlohmann::json mean = nlohmann::json::object();
  for (const auto& r : rows) {
    mean[r.id] = to_json(r.mean());
    mean[r.id]["seconds_per_image"] = r.n ? r.seconds / r.n : 0.0;
  }
  nlohmann::json notes = {
      {"camera", camera},
      {"images", files.size()},
      {"stride", ro.stride},
      {"noise_awgn_sigma_dn", cfg.sensor.noise.awgn_sigma_dn},
      {"scores", "sRGB in [0,1]: PSNR with range 1; SSIM Wang 2004 mean over R,G,B (and on luma)"},
      {"threads", thread_count()},
      {"mean", mean},
      {"per_image", per_image},
      {"fixed_point_formats", fixed_formats},
      {"thesis", {{"raw", {{"psnr_db", 22.63}, {"ssim", 0.59}}},
                  {"omp", {{"psnr_db", 25.8}, {"ssim", 0.80}, {"seconds", 17.09}}},
                  {"lista_t4", {{"psnr_db", 25.86}, {"ssim", 0.81}, {"seconds", 0.19, }, {"where", "FPGA"}}},
                  {"lista_t8", {{"psnr_db", 26.16}, {"ssim", 0.82}, {"seconds", 0.36}}}}}};
  {
    std::ofstream md(out / "table2.md.tmp");
    md << "| method (Kodak, " << files.size() << " images, Psi = 8, " << camera << ", AWGN " << cfg.sensor.noise.awgn_sigma_dn
       << " DN, stride 2, " << thread_count() << " threads) | PSNR dB | SSIM (RGB) | SSIM (luma) | s / image |\n|---|---|---|---|---|\n";
    for (const auto& r : rows) {
      const Scores s = r.mean();
      md << "| " << r.label << " | " << s.psnr << " | " << s.ssim << " | " << s.ssim_luma << " | "
         << (r.id == "raw" ? std::string() : std::to_string(r.n ? r.seconds / r.n : 0.0)) << " |\n";
    }
    md << "| thesis: raw | 22.63 | 0.59 | | |\n| thesis: OMP | 25.8 | 0.80 | | 17.09 (Xeon) |\n"
       << "| thesis: LISTA T = 4 | 25.86 | 0.81 | | 0.19 (FPGA) |\n| thesis: LISTA T = 8 | 26.16 | 0.82 | | 0.36 |\n";
  }
  fs::rename(out / "table2.md.tmp", out / "table2.md");

  // --- Fig. 36 planes, restored blindly: per-plane PSNR, LISTA (blind models) against OMP ---
  {
    const PlanesScene scene = fig36_planes_scene();
    const Image& aif = scene.aif;
    const Capture cap = simulate_capture(aif, psi_map_from_psi(cfg, scene.psi), psfs, cfg.sensor, CaptureOptions{}, derive_seed(globals().seed, 1000));
    std::vector<std::pair<std::string, Image>> outs{{"raw_demosaiced", cap.preview}};
    if (with_omp) outs.push_back({"omp_blind", sparse::restore_edof(cap.raw, *blind, eo)});
    for (const auto& m : models)
      if (m.name.find("blind") != std::string::npos)
        outs.push_back({m.name, lista::restore_lista(cap.raw, m.net, cfg.sensor.cfa, ro)});
    nlohmann::json planes = nlohmann::json::array();
    for (std::size_t k = 0; k < scene.psis.size(); ++k) {
      const Image mask = scene.interior(k);
      nlohmann::json p = {{"psi", scene.psis[k]}, {"source", scene.sources[k]}};
      for (const auto& [id, img] : outs) p[id] = to_json(score_srgb(aif, img, &mask));
      planes.push_back(p);
    }
    nlohmann::json whole;
    std::vector<Image> panels{linear_to_srgb(aif)};
    for (const auto& [id, img] : outs) {
      whole[id] = to_json(score_srgb(aif, img));
      panels.push_back(linear_to_srgb(img));
    }
    notes["fig36_planes"] = {{"planes", planes}, {"whole", whole},
                             {"layout", "five vertical strips of 153 px, Psi 0, 2, 4, 6, 8 left to right; per-plane scores "
                                        "on each strip's interior (16 px margin)"}};
    write_image(out / "fig36_planes_lista.png", reports::shrink(reports::side_by_side(panels), 2));
  }
  write_text_atomic(out / "notes.json", notes.dump(1) + "\n");
  print_json({{"mean", mean}, {"fig36_whole", notes["fig36_planes"]["whole"]}});
}
}  // namespace

void register_reproduce_lista(CLI::App& reproduce) {
  struct A {
    std::string out = "reports/lista", camera = "thesis-kowa", models;
    std::vector<std::string> names{"t4-psi8", "t8-psi8", "t4-blind", "t8-blind", "t4-psi8-ycbcr"};
    int limit = 0;
    bool no_omp = false;
  };
  auto a = std::make_shared<A>();
  auto* s = reproduce.add_subcommand("lista", "Table 2 with LISTA T = 4 / T = 8 (float and fixed point) and blind LISTA on the planes");
  s->add_option("--out", a->out, "Output folder")->capture_default_str();
  s->add_option("--camera", a->camera, "Camera preset or file")->capture_default_str();
  s->add_option("--models", a->models, "Folder of the LISTA models (default: models/lista)");
  s->add_option("--names", a->names, "Model names under it")->capture_default_str();
  s->add_option("--limit", a->limit, "Only the first N Kodak images (0: all)")->capture_default_str();
  s->add_flag("--no-omp", a->no_omp, "Skip the OMP rows (faster)");
  s->callback([a] {
    set_action([a] {
      reproduce_lista(a->out, a->camera, a->models.empty() ? lista::default_models_dir() : fs::path(a->models), a->names, a->limit,
                      !a->no_omp);
    });
  });
}

}  // namespace phasebench::cli
