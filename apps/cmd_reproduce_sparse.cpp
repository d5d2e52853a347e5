// phasebench reproduce sparse: Table 2 (raw input vs OMP at Psi = 8 on the Kodak images held out
// from dictionary training) and the Fig. 36-style planes scene restored blindly, with its sparse
// depth map. Numbers in notes.json and table2.md, pictures beside them.
#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "cli_common.h"
#include "phasebench/core/json_fields.h"
#include "phasebench/core/atomic_file.h"
#include "phasebench/core/image_io.h"
#include "phasebench/core/progress.h"
#include "phasebench/core/rng.h"
#include "phasebench/methods/sparse/depth.h"
#include "phasebench/methods/sparse/edof.h"
#include "phasebench/metrics/depth_metrics.h"
#include "phasebench/metrics/image_metrics.h"
#include "phasebench/reports/panels.h"
#include "phasebench/simulate/capture.h"
#include "phasebench/simulate/dataset.h"

namespace phasebench::cli {
namespace fs = std::filesystem;
using namespace simulate;

Scores score_srgb(const Image& ref_linear, const Image& test_linear, const metrics::Mask* mask) {
  const Image a = linear_to_srgb(ref_linear), b = linear_to_srgb(test_linear);
  const auto s = metrics::ssim_color(a, b, {}, mask);
  return {metrics::psnr(a, b, 1.0, mask), s.mean_rgb, s.luma};
}
nlohmann::json to_json(const Scores& s) { return {{"psnr_db", s.psnr}, {"ssim", s.ssim}, {"ssim_luma", s.ssim_luma}}; }

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

PlanesScene fig36_planes_scene() {
  PlanesScene p{{0, 2, 4, 6, 8}, {"kodim01.png", "kodim08.png", "kodim13.png", "kodim14.png", "kodim15.png"}, Image(768, 512, 3),
                Image(768, 512, {"Psi"})};
  const int W = p.aif.width, H = p.aif.height, sw = W / int(p.psis.size());
  for (std::size_t k = 0; k < p.psis.size(); ++k) {
    const Image tex = read_linear_rgb(shared_data_dir() / "kodak" / p.sources[k]);
    const int x1 = k + 1 == p.psis.size() ? W : int(k + 1) * sw;
    for (int y = 0; y < H; ++y)
      for (int x = int(k) * sw; x < x1; ++x) {
        for (int c = 0; c < 3; ++c) p.aif.at(x, y, c) = tex.at(x, y, c);
        p.psi.at(x, y) = float(p.psis[k]);
      }
  }
  return p;
}

Image PlanesScene::interior(std::size_t k) const {
  const int W = aif.width, H = aif.height, sw = W / int(psis.size());
  Image mask(W, H, 1, 0.0f);
  const int x0 = int(k) * sw + 16, x1 = (k + 1 == psis.size() ? W : int(k + 1) * sw) - 16;
  for (int y = 16; y < H - 16; ++y)
    for (int x = x0; x < x1; ++x) mask.at(x, y) = 1.0f;
  return mask;
}

namespace {

void reproduce_sparse(const fs::path& out, const std::string& camera, const fs::path& dict_dir, int stride,
                      const std::vector<double>& blind_psis, int limit,
                      const std::string& atom_blur) {
  fs::create_directories(out);
  const CameraConfig cfg = load_camera(camera);
  const Optics optics(cfg);
  PsfCache psfs(optics);
  const sparse::Dictionary sharp = sparse::load_dictionary(dict_dir);
  const sparse::ContextTraining context = atom_blur == "context" ? sparse::context_from_dictionary(sharp) : sparse::ContextTraining{};
  sparse::MultiFocusOptions blind_opt;
  blind_opt.context = context;
  blind_opt.psis = blind_psis;
  const sparse::MultiFocusDictionary blind(sharp, optics, blind_opt);
  sparse::MultiFocusOptions told_opt;
  told_opt.psis = {8};
  told_opt.context = context;
  const sparse::MultiFocusDictionary told(sharp, optics, told_opt);
  sparse::EdofOptions eo;
  eo.stride = stride;
  eo.noise_sigma_dn = cfg.sensor.noise.awgn_sigma_dn;
  nlohmann::json notes = {{"camera", camera},
                          {"dictionary", dict_dir.string()},
                          {"dictionary_sources", sharp.provenance.value("sources", nlohmann::json::array())},
                          {"stride", stride},
                          {"atom_blur", atom_blur},
                          {"blind_psis", blind_psis},
                          {"noise_awgn_sigma_dn", cfg.sensor.noise.awgn_sigma_dn},
                          {"scores", "sRGB in [0,1]: PSNR with range 1; SSIM Wang 2004 mean over R,G,B (and on luma)"}};

  // --- Table 2: every Kodak image at Psi = 8 ---
  auto files = list_images(shared_data_dir() / "kodak");
  if (limit > 0 && static_cast<int>(files.size()) > limit) files.resize(limit);
  nlohmann::json rows = nlohmann::json::array();
  Scores sum_raw, sum_blind, sum_told;
  double t_blind = 0, t_told = 0;
  Progress progress("Table 2 (Kodak, Psi = 8)", files.size());
  for (std::size_t i = 0; i < files.size(); ++i) {
    const Image aif = read_linear_rgb(files[i]);
    const PsiMap m = constant_psi_map(cfg, aif.width, aif.height, 8);
    CaptureOptions co;
    const Capture cap = simulate_capture(aif, m, psfs, cfg.sensor, co, derive_seed(globals().seed, i));
    sparse::EdofStats sb, st;
    const Image rb = sparse::restore_edof(cap.raw, blind, eo, &sb);
    const Image rt = sparse::restore_edof(cap.raw, told, eo, &st);
    const Scores s_raw = score_srgb(aif, cap.preview), s_b = score_srgb(aif, rb), s_t = score_srgb(aif, rt);
    rows.push_back({{"image", files[i].filename().string()}, {"raw_demosaiced", to_json(s_raw)},
                    {"omp_blind", to_json(s_b)}, {"omp_told_psi", to_json(s_t)},
                    {"omp_blind_seconds", sb.seconds}, {"omp_told_seconds", st.seconds},
                    {"omp_blind_mean_atoms", sb.mean_atoms}, {"omp_blind_sub_usage", sb.sub_usage}});
    for (auto [acc, s] : {std::pair{&sum_raw, s_raw}, {&sum_blind, s_b}, {&sum_told, s_t}}) {
      acc->psnr += s.psnr;
      acc->ssim += s.ssim;
      acc->ssim_luma += s.ssim_luma;
    }
    t_blind += sb.seconds;
    t_told += st.seconds;
    if (files[i].filename() == "kodim05.png") {  // a crop for the README
      const int x0 = 200, y0 = 120, w = 320, h = 240;
      write_image(out / "table2_kodim05.png",
                  reports::side_by_side({linear_to_srgb(crop(aif, x0, y0, w, h)), linear_to_srgb(crop(cap.preview, x0, y0, w, h)),
                                         linear_to_srgb(crop(rb, x0, y0, w, h))}));
    }
    progress.tick();
  }
  progress.finish();
  const double n = double(files.size());
  auto mean = [&](const Scores& s) { return Scores{s.psnr / n, s.ssim / n, s.ssim_luma / n}; };
  notes["table2"] = {{"images", rows},
                     {"mean", {{"raw_demosaiced", to_json(mean(sum_raw))}, {"omp_blind", to_json(mean(sum_blind))},
                               {"omp_told_psi", to_json(mean(sum_told))}, {"omp_blind_seconds", t_blind / n},
                               {"omp_told_seconds", t_told / n}}},
                     {"thesis", {{"raw", {{"psnr_db", 22.63}, {"ssim", 0.59}}}, {"omp", {{"psnr_db", 25.8}, {"ssim", 0.80}, {"seconds", 17.09}}}}}};
  {
    std::ofstream md(out / "table2.md.tmp");
    const Scores r = mean(sum_raw), b = mean(sum_blind), t = mean(sum_told);
    md << "| method (Kodak, " << files.size() << " images, Psi = 8, " << camera << ", AWGN " << cfg.sensor.noise.awgn_sigma_dn
       << " DN, stride " << stride << ") | PSNR dB | SSIM (RGB) | SSIM (luma) | s / image |\n|---|---|---|---|---|\n";
    md << "| raw input, demosaiced | " << r.psnr << " | " << r.ssim << " | " << r.ssim_luma << " | |\n";
    md << "| OMP blind, Psi {";
    for (std::size_t k = 0; k < blind_psis.size(); ++k) md << (k ? ", " : "") << blind_psis[k];
    md << "} | " << b.psnr << " | " << b.ssim << " | " << b.ssim_luma << " | " << t_blind / n << " |\n";
    md << "| OMP told Psi = 8 (upper bound) | " << t.psnr << " | " << t.ssim << " | " << t.ssim_luma << " | " << t_told / n << " |\n";
    md << "| thesis: raw | 22.63 | 0.59 | | |\n| thesis: OMP | 25.8 | 0.80 | | 17.09 (Xeon) |\n";
  }
  fs::rename(out / "table2.md.tmp", out / "table2.md");

  // --- Fig. 36: planes at Psi = 0, 2, 4, 6, 8, restored blindly; sparse depth ---
  {
    const PlanesScene scene = fig36_planes_scene();
    const Image& aif = scene.aif;
    const Image& psi = scene.psi;
    const PsiMap m = psi_map_from_psi(cfg, psi);
    CaptureOptions co;
    const Capture cap = simulate_capture(aif, m, psfs, cfg.sensor, co, derive_seed(globals().seed, 1000));
    write_image(out / "fig36_planes_raw.png", cap.raw, {PixelType::UInt16});  // inputs for the CLI methods
    write_image(out / "fig36_planes_psi.exr", psi);
    sparse::EdofStats sb;
    const Image rb = sparse::restore_edof(cap.raw, blind, eo, &sb);
    sparse::MultiFocusOptions depth_opt;
    depth_opt.psis = parse_number_grid("-4:10:1", "psis");
    depth_opt.context = context;
    const sparse::MultiFocusDictionary depth_dict(sharp, optics, depth_opt);
    sparse::SparseDepthOptions so;
    so.noise_sigma_dn = cfg.sensor.noise.awgn_sigma_dn;
    const auto t0 = std::chrono::steady_clock::now();
    const sparse::SparseDepth dep = sparse::estimate_sparse_depth(cap.raw, depth_dict, so);
    const double depth_seconds = seconds_since(t0);
    nlohmann::json planes = nlohmann::json::array();
    for (std::size_t k = 0; k < scene.psis.size(); ++k) {
      const Image mask = scene.interior(k);
      const auto pe = metrics::psi_errors(dep.psi, psi, &mask);
      planes.push_back({{"psi", scene.psis[k]}, {"source", scene.sources[k]}, {"raw_demosaiced", to_json(score_srgb(aif, cap.preview, &mask))},
                        {"omp_blind", to_json(score_srgb(aif, rb, &mask))}, {"depth_mad_psi", pe.mad}});
    }
    const auto all_err = metrics::psi_errors(dep.psi, psi);
    notes["fig36_planes"] = {{"planes", planes},
                             {"layout", "five vertical strips of 153 px, Psi 0, 2, 4, 6, 8 left to right"},
                             {"raw_demosaiced", to_json(score_srgb(aif, cap.preview))},
                             {"omp_blind", to_json(score_srgb(aif, rb))},
                             {"omp_blind_seconds", sb.seconds},
                             {"depth_candidates", depth_opt.psis},
                             {"depth_mad_psi", all_err.mad},
                             {"depth_filled_fraction", dep.filled_fraction},
                             {"depth_seconds", depth_seconds}};
    write_image(out / "fig36_planes_restore.png",
                reports::shrink(reports::side_by_side({linear_to_srgb(aif), linear_to_srgb(cap.preview), linear_to_srgb(rb)}), 2));
    write_image(out / "fig36_planes_depth.png",
                reports::shrink(reports::side_by_side({reports::false_colour(psi, cfg.psi_min, cfg.psi_max, 16),
                                                       reports::false_colour(dep.psi, cfg.psi_min, cfg.psi_max, 16),
                                                       dep.confidence}),
                                2));
  }
  write_text_atomic(out / "notes.json", notes.dump(1) + "\n");
  print_json({{"table2_mean", notes["table2"]["mean"]},
              {"fig36", {{"omp_blind", notes["fig36_planes"]["omp_blind"]}, {"depth_mad_psi", notes["fig36_planes"]["depth_mad_psi"]}}}});
}
}  // namespace

void register_reproduce_sparse(CLI::App& reproduce) {
  struct A {
    std::string out = "reports/sparse", camera = "thesis-kowa", dictionary, psis = "0,4,8", atom_blur = "context";
    int stride = 2, limit = 0;
  };
  auto a = std::make_shared<A>();
  auto* s = reproduce.add_subcommand("sparse", "Table 2 (Kodak at Psi = 8: raw vs OMP) and the Fig. 36 planes scene");
  s->add_option("--out", a->out, "Output folder")->capture_default_str();
  s->add_option("--camera", a->camera, "Camera preset or file")->capture_default_str();
  s->add_option("--dictionary", a->dictionary, "Dictionary folder (default: models/sparse/natural-192)");
  s->add_option("--psis", a->psis, "Psi values of the blind multi-focus dictionary")->capture_default_str();
  s->add_option("--stride", a->stride, "Patch stride")->capture_default_str()->check(CLI::Range(1, 8));
  s->add_option("--atom-blur", a->atom_blur, "context or zero")->capture_default_str()->check(CLI::IsMember({"context", "zero"}));
  s->add_option("--limit", a->limit, "Only the first N Kodak images (0: all)")->capture_default_str();
  s->callback([a] {
    set_action([a] {
      const fs::path d = a->dictionary.empty() ? sparse::default_dictionary_dir() : fs::path(a->dictionary);
      reproduce_sparse(a->out, a->camera, d, a->stride, parse_number_grid(a->psis, "--psis"), a->limit, a->atom_blur);
    });
  });
}

}  // namespace phasebench::cli
