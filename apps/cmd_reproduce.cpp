// phasebench reproduce optics: the thesis's optics figures (Fig. 7, 25, 26/27, 29/30) from the
// library, with the numbers behind them in notes.json.
#include <cmath>
#include <filesystem>

#include "cli_common.h"
#include "phasebench/core/folder_lock.h"
#include "phasebench/core/atomic_file.h"
#include "phasebench/core/json_fields.h"
#include "phasebench/reports/plot.h"
#include "phasebench/simulate/optics.h"
#include "phasebench/simulate/psfde.h"

namespace phasebench::cli {
namespace fs = std::filesystem;
using namespace simulate;

namespace {
std::vector<double> grid(double a, double b, double step) {
  return parse_number_grid(format_number(a) + ":" + format_number(b) + ":" + format_number(step), "grid");
}

void reproduce_optics(const fs::path& out, const fs::path& cams) {
  const FolderLock lock(out, "reproduce optics --out");
  fs::create_directories(out);
  nlohmann::json notes;
  auto cam = [&](const std::string& n) {
    fs::path p = cams / (n + ".json");
    return load_camera(fs::exists(p) ? p.string() : n);
  };

  {  // Fig. 7: MTF of a clear aperture for several defocus values (reference wavelength)
    Optics o(cam("clear"));
    reports::LinePlot p{"Fig. 7: clear-aperture MTF under defocus (450 nm)", "f / f_c", "MTF", {}, 0, 1.02};
    nlohmann::json j;
    for (double psi : {0.0, 1.0, 2.0, 4.0, 6.0, 8.0}) {
      reports::Series s{"Psi = " + format_number(psi), {}, {}};
      const double fc = o.cutoff_cycles_per_px(450);
      for (double nu : grid(0, 1, 0.01)) {
        s.x.push_back(nu);
        s.y.push_back(std::abs(o.otf(2, psi, nu * fc, 0)));
      }
      j[s.title] = s.y;
      p.series.push_back(s);
    }
    reports::write_plot(p, out / "fig07_defocus_mtf.svg");
    notes["fig07"] = {{"f_over_fc", grid(0, 1, 0.01)}, {"mtf", j}};
  }
  {  // Fig. 25: MTF at f_c / 4 against Psi, clear and single-ring 3 pi / 4 pi masks, per channel
    const auto psis = grid(-4, 10, 0.25);
    for (std::string n : {"clear", "ring-3pi", "ring-4pi"}) {
      Optics o(cam(n));
      reports::LinePlot p{"Fig. 25: MTF at f_c/4 vs Psi, " + n, "Psi", "MTF", {}, 0, 1.02};
      for (int c = 0; c < 3; ++c) {
        const double fc = o.cutoff_cycles_per_px(o.config().channels[c].wavelength_nm);
        reports::Series s{o.config().channels[c].name, psis, {}};
        for (double psi : psis) s.y.push_back(std::abs(o.otf(c, psi, 0.25 * fc, 0)));
        notes["fig25"][n][s.title] = s.y;
        p.series.push_back(s);
      }
      reports::write_plot(p, out / ("fig25_mtf_vs_psi_" + n + ".svg"));
    }
    notes["fig25"]["psi"] = psis;
  }
  const auto psis = grid(-4, 10, 0.25);
  const PsfdeGrid g{32, 0.125};
  // Fig. 26/27: joint PSFDE of the diffraction-limited system, with spherical aberration, and masks.
  MaskSearchOptions opt;
  opt.rings = 2;
  opt.radius_step = 0.05;
  opt.phase_step = M_PI / 4;
  opt.psis = grid(-4, 10, 1);
  opt.grid = {24, 0.125};
  auto searched = search_masks(cam("clear"), opt, true);
  // Compensation: with Z8 = 1.8 rad, the mask whose joint PSFDE comes closest to the thesis-kowa design.
  MaskSearchOptions comp = opt;
  comp.reference_curve = joint_psfde_curve(Optics(cam("thesis-kowa")), opt.psis, opt.grid);
  auto searched_ab = search_masks(cam("clear-spherical"), comp, true);
  notes["mask_search"] = {
      {"options", {{"rings", 2}, {"radius_step", 0.05}, {"phase_step", M_PI / 4}, {"phase_max", 5 * M_PI}, {"psi", opt.psis}}},
      {"diffraction_limited", {{"radii", searched.best.radii}, {"phases_rad", searched.best.phases},
                               {"merit", searched.best_merit}, {"seconds", searched.seconds}}},
      {"compensation_Z8_1.8", {{"radii", searched_ab.best.radii}, {"phases_rad", searched_ab.best.phases},
                            {"merit", searched_ab.best_merit}, {"seconds", searched_ab.seconds}}}};
  auto with_mask = [&](CameraConfig c, const MaskCandidate& m) {
    c.mask.radii = m.radii;
    c.mask.phases_rad = m.phases;
    return c;
  };
  struct Curve {
    std::string title;
    CameraConfig cfg;
  };
  auto run = [&](const std::string& title, const std::string& file, const std::vector<Curve>& curves,
                 const std::vector<double>* reference) {
    reports::LinePlot p{title, "Psi", "joint PSFDE (Eq. 48)", {}, 0, 0};
    nlohmann::json j;
    for (auto& c : curves) {
      auto y = joint_psfde_curve(Optics(c.cfg), psis, g);
      p.series.push_back({c.title, psis, y});
      j[c.title] = {{"merit_depth_min", depth_diversity_merit(y)}};
      if (reference) j[c.title]["merit_compensation"] = compensation_merit(y, *reference);
      j[c.title]["curve"] = y;
    }
    reports::write_plot(p, out / file);
    return j;
  };
  const auto design = joint_psfde_curve(Optics(cam("thesis-kowa")), psis, g);
  notes["fig26"] = run("Fig. 26/27: joint PSFDE", "fig26_joint_psfde.svg",
                       {{"DLIM (clear)", cam("clear")},
                        {"clear, Z8 = 1.8 rad", cam("clear-spherical")},
                        {"thesis-kowa mask", cam("thesis-kowa")},
                        {"thesis-3ring mask", cam("thesis-3ring")},
                        {"searched 2-ring mask", with_mask(cam("clear"), searched.best)}},
                       nullptr);
  notes["fig29"] = run("Fig. 29/30: Z8 = 1.8 rad compensation", "fig29_compensation.svg",
                       {{"design: thesis-kowa, no aberration", cam("thesis-kowa")},
                        {"clear, Z8 = 1.8", cam("clear-spherical")},
                        {"thesis-kowa mask, Z8 = 1.8", cam("kowa-spherical")},
                        {"compensating mask, Z8 = 1.8", with_mask(cam("clear-spherical"), searched_ab.best)}},
                       &design);
  notes["psi"] = psis;
  write_text_atomic(out / "notes.json", notes.dump(1) + "\n");
}
}  // namespace

void register_reproduce(CLI::App& app) {
  auto* r = app.add_subcommand("reproduce", "Reproduce the thesis's figures");
  r->require_subcommand(1);
  auto out = std::make_shared<std::string>("reports/optics");
  auto cams = std::make_shared<std::string>("reports/optics/cameras");
  auto* o = r->add_subcommand("optics", "Fig. 7, 25, 26/27, 29/30 as SVG with notes.json");
  o->add_option("--out", *out, "Output folder")->capture_default_str();
  o->add_option("--cameras", *cams, "Folder of the figure-specific camera configs")->capture_default_str();
  o->callback([out, cams] { set_action([out, cams] { reproduce_optics(*out, *cams); }); });
  register_reproduce_imaging(*r);
  register_reproduce_tables(*r);
}

}  // namespace phasebench::cli
