// Optics commands: camera, psf, mtf, depth-to-psi, psi-to-depth.
#include <cmath>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "cli_common.h"
#include "phasebench/core/error.h"
#include "phasebench/core/image_io.h"
#include "phasebench/core/json_fields.h"
#include "phasebench/reports/plot.h"
#include "phasebench/core/atomic_file.h"
#include "phasebench/core/progress.h"
#include "phasebench/simulate/optics.h"
#include "phasebench/simulate/psfde.h"

namespace phasebench::cli {
using simulate::Optics;
namespace {

nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json("inf"); }

nlohmann::json optics_summary(const Optics& o) {
  const auto& c = o.config();
  nlohmann::json j;
  j["aperture_diameter_mm"] = c.aperture_diameter_mm();
  j["image_distance_mm"] = c.image_distance_mm();
  j["psi_infinity"] = o.psi_infinity();
  j["near_limit_m"] = num(o.near_limit_m());
  j["far_limit_m"] = num(o.far_limit_m());
  j["pixel_quadrature_nodes"] = o.pixel_quadrature_nodes();
  nlohmann::json ch = nlohmann::json::array();
  for (int k = 0; k < o.channel_count(); ++k) {
    const double l = c.channels[k].wavelength_nm;
    ch.push_back({{"name", c.channels[k].name}, {"wavelength_nm", l}, {"psi_scale", o.psi_scale(l)},
                  {"mask_phase_scale", o.mask_phase_scale(l)}, {"cutoff_cycles_per_px", o.cutoff_cycles_per_px(l)},
                  {"airy_first_zero_px", 1.21967 * l * 1e-3 * c.image_distance_mm() / c.aperture_diameter_mm() /
                                             c.sensor.pixel_pitch_um}});
  }
  j["channels"] = ch;
  return j;
}

// Psi values of the optics commands: finite and within +-1000, the bound of a camera's own range.
double checked_psi(const std::string& option, double psi) { return check_number(option, psi, -1000, 1000); }
std::vector<double> psi_grid(const std::string& text, const std::string& option) {
  auto psis = parse_number_grid(text, option);
  if (psis.size() > 100000) throw UsageError(option + " " + text + ": more than 100000 values");
  for (double p : psis) checked_psi(option, p);
  return psis;
}

void add_camera_option(CLI::App* c, std::string& camera) {
  c->add_option("--camera", camera, "Camera preset (configs/cameras) or JSON file")->capture_default_str();
}

}  // namespace

void register_optics(CLI::App& app) {
  {  // camera
    auto camera = std::make_shared<std::string>("thesis-kowa");
    auto* c = app.add_subcommand("camera", "Validate a camera config and print it resolved, with derived optics");
    add_camera_option(c, *camera);
    c->callback([camera] {
      set_action([camera] {
        Optics o(simulate::load_camera(*camera));
        print_json({{"config", o.config().to_json()}, {"derived", optics_summary(o)}});
      });
    });
  }
  {  // psf
    struct A {
      std::string camera = "thesis-kowa", out;
      double psi = 0;
      int size = 0;
      bool json = false;
    };
    auto a = std::make_shared<A>();
    auto* c = app.add_subcommand("psf", "Per-channel PSF at one Psi as an EXR (R,G,B; odd size; each channel sums to 1)");
    add_camera_option(c, a->camera);
    c->add_option("--psi", a->psi, "Defocus Psi at the reference wavelength")->required();
    c->add_option("--out", a->out, "Output EXR")->required();
    c->add_option("--size", a->size, "Kernel size in pixels (odd; 0: by the energy rule)")->capture_default_str();
    c->add_flag("--json", a->json, "Print a JSON summary");
    c->callback([a] {
      set_action([a] {
        if (a->size != 0 && (a->size < 1 || a->size % 2 == 0 || a->size > 4095))
          throw UsageError("--size " + std::to_string(a->size) + ": must be odd, 1 ... 4095 (or 0 for the energy rule)");
        // |Psi| <= 1000 is the bound of a camera's own psi range; beyond it the Hankel quadrature
        // grows without limit and no kernel holds the blur.
        checked_psi("--psi", a->psi);
        // A PSF is unit-sum floating point: an 8-bit PNG would round most of it to zero.
        check_output("psf", "--out", a->out, {".exr"}, {});
        Optics o(simulate::load_camera(a->camera));
        Image img;
        nlohmann::json ch = nlohmann::json::array();
        if (a->size) {
          img = Image(a->size, a->size, std::vector<std::string>{"R", "G", "B"});
          for (int k = 0; k < 3; ++k) {
            auto kk = o.channel_psf(k, a->psi, a->size);
            for (int i = 0; i < a->size * a->size; ++i) img.plane(k)[i] = float(kk.v[i]);
            ch.push_back({{"name", img.channel_names[k]}, {"size", kk.size}, {"captured_energy", kk.captured_energy}});
          }
        } else {
          img = o.psf_image(a->psi);
          for (int k = 0; k < 3; ++k) {
            auto kk = o.channel_psf(k, a->psi);
            ch.push_back({{"name", img.channel_names[k]}, {"size", kk.size}, {"captured_energy", kk.captured_energy}});
          }
        }
        write_image(a->out, img);
        if (a->json)
          print_json({{"out", a->out}, {"psi", a->psi}, {"size", img.width}, {"channels", ch},
                      {"depth_m", num(o.depth_from_psi(a->psi))}});
      });
    });
  }
  {  // mtf
    struct A {
      std::string camera = "thesis-kowa", psi_range, plot;
      double psi = 0, freq = -1, freq_fc = -1;
      int points = 51;
      bool pixel = false, json = true;
    };
    auto a = std::make_shared<A>();
    auto* c = app.add_subcommand("mtf", "MTF from the pupil autocorrelation: radial curves at one Psi, or MTF vs Psi at one frequency");
    add_camera_option(c, a->camera);
    c->add_option("--psi", a->psi, "Psi for radial MTF curves")->capture_default_str();
    c->add_option("--psi-range", a->psi_range, "A:B:STEP: MTF against Psi at --freq or --freq-fc");
    c->add_option("--freq", a->freq, "Frequency in cycles per pixel (with --psi-range)");
    c->add_option("--freq-fc", a->freq_fc, "Frequency as a fraction of each channel's cutoff f_c (with --psi-range)");
    c->add_option("--points", a->points, "Frequency samples from 0 to min(f_c, 0.5) cycles/px")->capture_default_str();
    c->add_flag("--pixel", a->pixel, "Include the pixel aperture (sinc)");
    c->add_option("--plot", a->plot, "Also write an SVG or PNG plot");
    c->callback([a] {
      set_action([a] {
        if (!a->plot.empty()) check_output("mtf", "--plot", a->plot, {".svg", ".png"}, {});
        Optics o(simulate::load_camera(a->camera));
        nlohmann::json out;
        reports::LinePlot plot;
        plot.ylabel = "MTF";
        plot.ymin = 0;
        plot.ymax = 1.02;
        const auto& cfg = o.config();
        if (!a->psi_range.empty()) {
          if ((a->freq < 0) == (a->freq_fc < 0)) throw UsageError("--psi-range needs exactly one of --freq, --freq-fc");
          auto psis = psi_grid(a->psi_range, "--psi-range");
          if (a->freq >= 0) check_number("--freq", a->freq, 0, 1e6);
          if (a->freq_fc >= 0) check_number("--freq-fc", a->freq_fc, 0, 1e6);
          out["psi"] = psis;
          plot.title = cfg.name + ": MTF vs Psi at " +
                       (a->freq >= 0 ? format_number(a->freq) + " cycles/px" : format_number(a->freq_fc) + " f_c");
          plot.xlabel = "Psi";
          for (int k = 0; k < o.channel_count(); ++k) {
            const double f = a->freq >= 0 ? a->freq : a->freq_fc * o.cutoff_cycles_per_px(cfg.channels[k].wavelength_nm);
            reports::Series s{cfg.channels[k].name, psis, {}};
            for (double p : psis) s.y.push_back(std::abs(o.otf(k, p, f, 0, a->pixel)));
            out["channels"][cfg.channels[k].name] = {{"freq_cycles_per_px", f}, {"mtf", s.y}};
            plot.series.push_back(s);
          }
        } else {
          checked_psi("--psi", a->psi);
          if (a->points < 2 || a->points > 100000) throw UsageError("--points " + std::to_string(a->points) + ": must be 2 ... 100000");
          out["psi"] = a->psi;
          plot.title = cfg.name + ": MTF at Psi = " + format_number(a->psi);
          plot.xlabel = "cycles per pixel";
          for (int k = 0; k < o.channel_count(); ++k) {
            const double fc = o.cutoff_cycles_per_px(cfg.channels[k].wavelength_nm);
            const double fmax = std::min(fc, 0.5);
            reports::Series s{cfg.channels[k].name, {}, {}};
            std::vector<double> rel;
            for (int i = 0; i < a->points; ++i) {
              const double f = fmax * i / std::max(1, a->points - 1);
              s.x.push_back(f);
              rel.push_back(f / fc);
              s.y.push_back(std::abs(o.otf(k, a->psi, f, 0, a->pixel)));
            }
            out["channels"][cfg.channels[k].name] = {{"cutoff_cycles_per_px", fc}, {"freq_cycles_per_px", s.x},
                                                     {"freq_over_fc", rel}, {"mtf", s.y}};
            plot.series.push_back(s);
          }
        }
        if (!a->plot.empty()) {
          reports::write_plot(plot, a->plot);
          out["plot"] = a->plot;
        }
        print_json(out);
      });
    });
  }
  {  // psfde
    struct A {
      std::string camera = "thesis-kowa", psi_range = "-4:10:0.5", plot, reference;
      double r_max = 32;
    };
    auto a = std::make_shared<A>();
    auto* c = app.add_subcommand("psfde", "PSF-derivative energy per channel and joint (Eq. 47-48) with the merits (Eq. 49-50)");
    add_camera_option(c, a->camera);
    c->add_option("--psi-range", a->psi_range, "A:B:STEP")->capture_default_str();
    c->add_option("--r-max", a->r_max, "Integration radius in pixels")->capture_default_str();
    c->add_option("--reference", a->reference, "Reference camera for the compensation merit (Eq. 50)");
    c->add_option("--plot", a->plot, "Also write an SVG or PNG plot");
    c->callback([a] {
      set_action([a] {
        if (!a->plot.empty()) check_output("psfde", "--plot", a->plot, {".svg", ".png"}, {});
        auto psis = psi_grid(a->psi_range, "--psi-range");
        check_number("--r-max", a->r_max, 1, 1024);
        Optics o(simulate::load_camera(a->camera));
        simulate::PsfdeGrid g{a->r_max, 0.125};
        nlohmann::json out;
        out["psi"] = psis;
        reports::LinePlot plot;
        plot.title = o.config().name + ": PSF-derivative energy";
        plot.xlabel = "Psi";
        plot.ylabel = "PSFDE";
        std::vector<double> joint(psis.size(), 0.0);
        for (int k = 0; k < o.channel_count(); ++k) {
          reports::Series s{o.config().channels[k].name, psis, {}};
          for (std::size_t i = 0; i < psis.size(); ++i) {
            s.y.push_back(simulate::psfde(o, k, psis[i], g));
            joint[i] += s.y.back();
          }
          out["channels"][s.title] = s.y;
          plot.series.push_back(s);
        }
        plot.series.push_back({"joint (Eq. 48)", psis, joint});
        out["joint"] = joint;
        out["depth_diversity_merit"] = simulate::depth_diversity_merit(joint);
        if (!a->reference.empty()) {
          Optics r(simulate::load_camera(a->reference));
          out["compensation_merit"] = simulate::compensation_merit(joint, simulate::joint_psfde_curve(r, psis, g));
        }
        if (!a->plot.empty()) {
          reports::write_plot(plot, a->plot);
          out["plot"] = a->plot;
        }
        print_json(out);
      });
    });
  }
  {  // mask-search
    struct A {
      std::string camera = "clear", psi_range = "-4:10:1", out_config;
      int rings = 2;
      bool fast = false, no_prune = false;
      double radius_step = 0.05, phase_step = M_PI / 2, phase_max = 5 * M_PI, r_max = 24;
      std::size_t max_candidates = 0;
    };
    auto a = std::make_shared<A>();
    auto* c = app.add_subcommand("mask-search", "Search ring radii and phases for the largest depth-diversity merit (Sec. 3.3, App. A)");
    add_camera_option(c, a->camera);
    c->add_option("--rings", a->rings, "Number of rings")->capture_default_str();
    c->add_flag("--fast", a->fast, "Appendix A's precomputed elementary-annulus fields (else brute force)");
    c->add_option("--radius-step", a->radius_step, "Grid of ring edges")->capture_default_str();
    c->add_option("--phase-step", a->phase_step, "Grid of ring phases (rad)")->capture_default_str();
    c->add_option("--phase-max", a->phase_max, "Largest phase (rad; Sec. 3.3: 5 pi)")->capture_default_str();
    c->add_option("--psi-range", a->psi_range, "Psi values of the merit, A:B:STEP")->capture_default_str();
    c->add_option("--r-max", a->r_max, "PSFDE integration radius in pixels")->capture_default_str();
    c->add_option("--max-candidates", a->max_candidates, "Stop after this many candidates (0: all)");
    c->add_flag("--no-prune", a->no_prune, "Evaluate every candidate fully");
    c->add_option("--out-config", a->out_config, "Write the camera config with the best mask here");
    c->callback([a] {
      set_action([a] {
        auto base = simulate::load_camera(a->camera);
        simulate::MaskSearchOptions opt;
        opt.rings = a->rings;
        opt.radius_step = a->radius_step;
        opt.phase_step = a->phase_step;
        opt.phase_max = a->phase_max;
        opt.psis = psi_grid(a->psi_range, "--psi-range");
        check_number("--r-max", a->r_max, 1, 1024);
        opt.grid = {a->r_max, 0.125};
        opt.prune = !a->no_prune;
        opt.max_candidates = a->max_candidates;
        const auto n = simulate::enumerate_masks(opt).size();
        Progress bar("mask-search", n);
        auto r = simulate::search_masks(base, opt, a->fast, [&](std::size_t k) { bar.tick(k); });
        bar.finish();
        nlohmann::json out = {{"candidates", n}, {"evaluated", r.evaluated}, {"pruned", r.pruned},
                              {"seconds", r.seconds}, {"method", a->fast ? "fast (Appendix A)" : "brute force"},
                              {"best", {{"radii", r.best.radii}, {"phases_rad", r.best.phases}, {"merit", r.best_merit}}}};
        if (!a->out_config.empty()) {
          auto cfg = base;
          cfg.name = base.name + "-searched";
          cfg.mask.radii = r.best.radii;
          cfg.mask.phases_rad = r.best.phases;
          write_text_atomic(a->out_config, cfg.to_json().dump(2) + "\n");
          out["config"] = a->out_config;
        }
        print_json(out);
      });
    });
  }
  {  // depth-to-psi / psi-to-depth
    auto camera = std::make_shared<std::string>("thesis-kowa");
    auto depth = std::make_shared<double>(1.0);
    auto* c = app.add_subcommand("depth-to-psi", "Psi of an object distance (Eq. 20); 'inf' for infinity");
    add_camera_option(c, *camera);
    auto ds = std::make_shared<std::string>();
    c->add_option("--depth-m", *ds, "Object distance in metres (or inf)")->required();
    c->callback([camera, ds] {
      set_action([camera, ds] {
        Optics o(simulate::load_camera(*camera));
        double z = 0;
        if (*ds == "inf" || *ds == "infinity") z = INFINITY;
        else {
          try {
            z = std::stod(*ds);
          } catch (...) {
            throw UsageError("--depth-m: \"" + *ds + "\" is not a number");
          }
        }
        if (!(z > 0)) throw UsageError("--depth-m must be positive");
        const double p = o.psi_from_depth(z);
        const auto& cfg = o.config();
        print_json({{"depth_m", num(z)}, {"psi", p}, {"in_range", p >= cfg.psi_min && p <= cfg.psi_max},
                    {"working_range_m", {num(o.near_limit_m()), num(o.far_limit_m())}}});
      });
    });
    auto camera2 = std::make_shared<std::string>("thesis-kowa");
    auto psi = std::make_shared<double>(0);
    auto* c2 = app.add_subcommand("psi-to-depth", "Object distance of a Psi (Eq. 68)");
    add_camera_option(c2, *camera2);
    c2->add_option("--psi", *psi, "Psi at the reference wavelength")->required();
    c2->callback([camera2, psi] {
      set_action([camera2, psi] {
        checked_psi("--psi", *psi);
        Optics o(simulate::load_camera(*camera2));
        print_json({{"psi", *psi}, {"depth_m", num(o.depth_from_psi(*psi))}, {"psi_infinity", o.psi_infinity()}});
      });
    });
  }
}

}  // namespace phasebench::cli
