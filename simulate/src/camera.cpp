#include "phasebench/simulate/camera.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "phasebench/core/json_fields.h"

#ifndef PHASEBENCH_CONFIG_DIR_DEFAULT
#define PHASEBENCH_CONFIG_DIR_DEFAULT "configs"
#endif

namespace phasebench::simulate {
using nlohmann::json;
namespace fs = std::filesystem;

std::string to_string(Cfa c) {
  switch (c) {
    case Cfa::RGGB: return "RGGB";
    case Cfa::GRBG: return "GRBG";
    case Cfa::GBRG: return "GBRG";
    case Cfa::BGGR: return "BGGR";
  }
  return "?";
}

Cfa parse_cfa(const std::string& s) {
  if (s == "RGGB") return Cfa::RGGB;
  if (s == "GRBG") return Cfa::GRBG;
  if (s == "GBRG") return Cfa::GBRG;
  if (s == "BGGR") return Cfa::BGGR;
  throw ConfigError("cfa: \"" + s + "\" is not one of RGGB, GRBG, GBRG, BGGR");
}

double CameraConfig::image_distance_mm() const {
  const double f = focal_length_mm, z = focus_distance_m * 1e3;
  return 1.0 / (1.0 / f - 1.0 / z);
}

int CameraConfig::psi_count() const { return int(std::floor((psi_max - psi_min) / psi_step + 1e-9)) + 1; }
double CameraConfig::psi_at(int k) const {
  // Rounded to 1e-9 so that a grid of 0.1 steps holds exactly the decimal values.
  return std::round((psi_min + k * psi_step) * 1e9) / 1e9;
}

namespace {
const std::vector<std::string> kChannelNames = {"R", "G", "B"};
const std::vector<double> kDefaultWavelength = {600, 530, 450};
}  // namespace

CameraConfig CameraConfig::from_json(const json& j) {
  CameraConfig c;
  JsonFields root(j, "");
  c.name = root.string("name", {}, std::string("custom"));
  root.string("description", {}, std::string());

  auto lens = root.object("lens", true);
  c.focal_length_mm = lens->number("focal_length_mm", 0.1, 2000, std::nullopt, true);
  if (lens->has("f_number") && lens->has("aperture_diameter_mm"))
    config_fail("lens", "give f_number or aperture_diameter_mm, not both");
  if (lens->has("aperture_diameter_mm"))
    c.f_number = c.focal_length_mm / lens->number("aperture_diameter_mm", 0.01, 500, std::nullopt, true);
  else
    c.f_number = lens->number("f_number", 0.5, 128);
  if (c.f_number < 0.5) config_fail("lens.aperture_diameter_mm", "gives F/" + format_number(c.f_number) + ", faster than F/0.5");
  c.focus_distance_m = lens->number("focus_distance_m", 0, 1e6, std::nullopt, true);
  if (c.focus_distance_m * 1e3 <= c.focal_length_mm * 1.0001)
    config_fail("lens.focus_distance_m", format_number(c.focus_distance_m) + " m is not beyond the focal length");
  lens->finish();

  if (auto s = root.object("sensor", true)) {
    c.sensor.pixel_pitch_um = s->number("pixel_pitch_um", 0.1, 100);
    c.sensor.width_px = s->integer("width_px", 1, 65536, 1024);
    c.sensor.height_px = s->integer("height_px", 1, 65536, 512);
    c.sensor.cfa = parse_cfa(s->string("cfa", {"RGGB", "GRBG", "GBRG", "BGGR"}, std::string("RGGB")));
    c.sensor.bit_depth = s->integer("bit_depth", 8, 16, 8);
    if (auto n = s->object("noise")) {
      c.sensor.noise.awgn_sigma_dn = n->number("awgn_sigma_dn", 0, 255, 3.0);
      c.sensor.noise.poisson_gain_e_per_dn = n->number("poisson_gain_e_per_dn", 0, 1e6, 0.0);
      c.sensor.noise.read_noise_e = n->number("read_noise_e", 0, 1e4, 0.0);
      n->finish();
    }
    s->finish();
  }

  c.psi_reference_wavelength_nm = root.number("psi_reference_wavelength_nm", 200, 2000, 450.0);

  // Channels: {"R": 600, ...} or {"R": {"spectrum_nm": [...], "weight": [...]}, ...}
  c.channels.clear();
  auto chans = root.object("wavelengths_nm");
  for (int k = 0; k < 3; ++k) {
    Channel ch;
    ch.name = kChannelNames[k];
    ch.wavelength_nm = kDefaultWavelength[k];
    if (chans && chans->has(ch.name)) {
      const json* v = chans->raw(ch.name);
      std::string f = chans->field_path(ch.name);
      if (v->is_number()) {
        ch.wavelength_nm = chans->number(ch.name, 200, 2000);
      } else {
        JsonFields sp(*v, f);
        ch.spectrum_nm = sp.numbers("spectrum_nm", 200, 2000);
        ch.spectrum_weight = sp.numbers("weight", 0, 1e9);
        sp.finish();
        if (ch.spectrum_nm.empty()) config_fail(f + ".spectrum_nm", "must not be empty");
        if (ch.spectrum_nm.size() != ch.spectrum_weight.size())
          config_fail(f + ".weight", "has " + std::to_string(ch.spectrum_weight.size()) + " values for " +
                                         std::to_string(ch.spectrum_nm.size()) + " wavelengths");
        double sw = 0, swl = 0;
        for (std::size_t i = 0; i < ch.spectrum_nm.size(); ++i) {
          sw += ch.spectrum_weight[i];
          swl += ch.spectrum_weight[i] * ch.spectrum_nm[i];
        }
        if (!(sw > 0)) config_fail(f + ".weight", "must not be all zero");
        ch.wavelength_nm = swl / sw;
      }
    }
    c.channels.push_back(ch);
  }
  if (chans) chans->finish();

  if (auto p = root.object("psi")) {
    c.psi_min = p->number("min", -1000, 1000, -4.0);
    c.psi_max = p->number("max", -1000, 1000, 10.0);
    c.psi_step = p->number("step", 0, 100, 0.1, true);
    if (c.psi_max < c.psi_min) config_fail("psi.max", format_number(c.psi_max) + " is smaller than psi.min " + format_number(c.psi_min));
    // Counted in double: a tiny step must not overflow psi_count()'s int before it is refused.
    if ((c.psi_max - c.psi_min) / c.psi_step + 1 > 100000)
      config_fail("psi.step", format_number(c.psi_step) + " gives more than 100000 Psi samples over [psi.min, psi.max]");
    p->finish();
  }

  if (auto m = root.object("mask")) {
    c.mask.radii = m->numbers("radii", 0, 1, std::vector<double>{});
    c.mask.phases_rad = m->numbers("phases_rad", -1000, 1000, std::vector<double>{});
    c.mask.glass = m->string("glass", {"ideal", "soda-lime"}, std::string("ideal"));
    for (std::size_t i = 1; i < c.mask.radii.size(); ++i)
      if (c.mask.radii[i] < c.mask.radii[i - 1])
        config_fail("mask.radii[" + std::to_string(i) + "]", format_number(c.mask.radii[i]) + " is smaller than radii[" +
                                                                std::to_string(i - 1) + "] " + format_number(c.mask.radii[i - 1]));
    if (!c.mask.radii.empty() && c.mask.phases_rad.size() + 1 != c.mask.radii.size())
      config_fail("mask.phases_rad", "needs one phase per ring: " + std::to_string(c.mask.radii.size() - 1) +
                                         " for " + std::to_string(c.mask.radii.size()) + " radii, got " +
                                         std::to_string(c.mask.phases_rad.size()));
    if (c.mask.radii.empty() && !c.mask.phases_rad.empty()) config_fail("mask.radii", "is required with phases_rad");
    if (c.mask.radii.size() == 1) config_fail("mask.radii", "needs at least two edges");
    m->finish();
  }

  if (auto z = root.object("aberrations")) {
    for (const char* unit : {"zernike_rad", "zernike_waves"}) {
      auto zz = z->object(unit);
      if (!zz) continue;
      const json* raw = z->raw(unit);
      for (auto it = raw->begin(); it != raw->end(); ++it) {
        int idx = -1;
        try {
          idx = std::stoi(it.key());
        } catch (...) {
        }
        if (idx < 0 || idx > 8 || std::to_string(idx) != it.key())
          config_fail(zz->field_path(it.key()), "Zernike index must be 0..8 (Table 1: 3 defocus, 4-5 astigmatism, 6-7 coma, 8 spherical)");
        double v = zz->number(it.key(), -1000, 1000);
        c.zernike_rad[idx] += std::string(unit) == "zernike_waves" ? 2 * M_PI * v : v;
      }
      zz->finish();
    }
    z->finish();
  }

  if (auto p = root.object("psf")) {
    c.psf.energy_fraction = p->number("energy_fraction", 0.5, 0.99999, 0.99);
    c.psf.max_kernel_px = p->integer("max_kernel_px", 3, 2047, 129);
    c.psf.min_kernel_px = p->integer("min_kernel_px", 1, 2047, 3);
    c.psf.pixel_integration = p->boolean("pixel_integration", true);
    if (c.psf.max_kernel_px % 2 == 0) config_fail("psf.max_kernel_px", "must be odd");
    if (c.psf.min_kernel_px % 2 == 0) config_fail("psf.min_kernel_px", "must be odd");
    if (c.psf.min_kernel_px > c.psf.max_kernel_px) config_fail("psf.min_kernel_px", "is larger than max_kernel_px");
    p->finish();
  }
  root.finish();
  return c;
}

json CameraConfig::to_json() const {
  json j;
  j["name"] = name;
  j["lens"] = {{"focal_length_mm", focal_length_mm}, {"f_number", f_number}, {"focus_distance_m", focus_distance_m}};
  j["sensor"] = {{"pixel_pitch_um", sensor.pixel_pitch_um}, {"width_px", sensor.width_px},
                 {"height_px", sensor.height_px}, {"cfa", to_string(sensor.cfa)}, {"bit_depth", sensor.bit_depth},
                 {"noise", {{"awgn_sigma_dn", sensor.noise.awgn_sigma_dn},
                            {"poisson_gain_e_per_dn", sensor.noise.poisson_gain_e_per_dn},
                            {"read_noise_e", sensor.noise.read_noise_e}}}};
  json w = json::object();
  for (auto& ch : channels) {
    if (ch.spectrum_nm.empty()) w[ch.name] = ch.wavelength_nm;
    else w[ch.name] = {{"spectrum_nm", ch.spectrum_nm}, {"weight", ch.spectrum_weight}};
  }
  j["wavelengths_nm"] = w;
  j["psi_reference_wavelength_nm"] = psi_reference_wavelength_nm;
  j["psi"] = {{"min", psi_min}, {"max", psi_max}, {"step", psi_step}};
  j["mask"] = {{"radii", mask.radii}, {"phases_rad", mask.phases_rad}, {"glass", mask.glass}};
  json z = json::object();
  for (auto& [k, v] : zernike_rad) z[std::to_string(k)] = v;
  j["aberrations"] = {{"zernike_rad", z}};
  j["psf"] = {{"energy_fraction", psf.energy_fraction}, {"max_kernel_px", psf.max_kernel_px},
              {"min_kernel_px", psf.min_kernel_px}, {"pixel_integration", psf.pixel_integration}};
  return j;
}

std::string config_dir() {
  if (const char* e = std::getenv("PHASEBENCH_CONFIG_DIR")) return e;
  return PHASEBENCH_CONFIG_DIR_DEFAULT;
}

std::vector<std::string> camera_presets() {
  std::vector<std::string> out;
  std::error_code ec;
  for (auto& e : fs::directory_iterator(fs::path(config_dir()) / "cameras", ec))
    if (e.path().extension() == ".json") out.push_back(e.path().stem().string());
  std::sort(out.begin(), out.end());
  return out;
}

CameraConfig load_camera(const std::string& spec) {
  fs::path p(spec);
  if (!fs::exists(p)) {
    fs::path preset = fs::path(config_dir()) / "cameras" / (spec + ".json");
    if (!fs::exists(preset)) {
      std::string list;
      for (auto& n : camera_presets()) list += (list.empty() ? "" : ", ") + n;
      throw ConfigError("camera \"" + spec + "\" is neither a file nor a preset (presets: " + list + ")");
    }
    p = preset;
  }
  json j = load_json_file(p.string());
  try {
    return CameraConfig::from_json(j);
  } catch (const ConfigError& e) {
    throw ConfigError(p.string() + ": " + e.what());
  }
}

}  // namespace phasebench::simulate
