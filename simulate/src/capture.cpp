#include "phasebench/simulate/capture.h"

#include <chrono>

#include "phasebench/core/atomic_file.h"
#include "phasebench/core/image_io.h"

namespace phasebench::simulate {

Capture simulate_capture(const Image& rgb, const PsiMap& map, PsfCache& psfs, const Sensor& sensor, const CaptureOptions& opt,
                         std::uint64_t seed) {
  Capture cap;
  cap.coded_rgb = form_coded_image(rgb, map, psfs, opt.imaging, &cap.stats);
  if (opt.write_aif) cap.aif = rgb;
  const auto t0 = std::chrono::steady_clock::now();
  Noise noise = sensor.noise;
  if (!opt.noise) noise = Noise{0, 0, 0};
  cap.raw = sensor_readout(mosaic(cap.coded_rgb, sensor.cfa), noise, sensor.bit_depth, seed);
  if (opt.write_preview && rgb.width >= 2 && rgb.height >= 2) cap.preview = demosaic(cap.raw, sensor.cfa);
  cap.sensor_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return cap;
}

nlohmann::json psi_summary(const CameraConfig& cfg, const PsiMap& map) {
  nlohmann::json hist = nlohmann::json::array();
  for (int k : map.occupied_bins()) hist.push_back({{"bin", k}, {"psi", cfg.psi_at(k)}, {"pixels", map.histogram[k]}});
  return {{"occupied_bins", map.occupied_bins().size()},
          {"histogram", hist},
          {"clamped_near_pixels", map.clamped_near},
          {"clamped_far_pixels", map.clamped_far},
          {"clamped_fraction", map.clamped_fraction()},
          {"background_pixels", map.background},
          {"invalid_pixels", map.invalid}};
}

Image labels_image(const CameraConfig& cfg, const PsiMap& map) {
  const double scale = cfg.psi_count() > 256 ? 65535.0 : 255.0;
  Image img(map.width, map.height, std::vector<std::string>{"Y"});
  for (std::size_t i = 0; i < map.bin.size(); ++i) img.data[i] = float(map.bin[i] / scale);
  return img;
}

nlohmann::json write_capture(const std::filesystem::path& dir, const Capture& cap, const PsiMap& map,
                             const Optics& optics, const CaptureOptions& opt, std::uint64_t seed,
                             const nlohmann::json& extra) {
  namespace fs = std::filesystem;
  const auto& cfg = optics.config();
  fs::create_directories(dir);
  nlohmann::json files = nlohmann::json::object();
  auto put = [&](const std::string& name, const Image& img, PixelType type, const std::string& what) {
    write_image(dir / name, img, WriteOptions{type});
    files[name] = what;
  };
  put("raw.png", cap.raw, PixelType::UInt16,
      "Bayer mosaic (" + to_string(cfg.sensor.cfa) + "), " + std::to_string(cfg.sensor.bit_depth) +
          "-bit values stored as k/(2^bits-1) in 16-bit PNG, linear");
  if (opt.raw_exr) put("raw.exr", cap.raw, PixelType::Float, "the same mosaic as float");
  if (!cap.aif.empty()) put("aif.exr", cap.aif, PixelType::Float, "all-in-focus input, linear RGB (ground truth)");
  put("coded_rgb.exr", cap.coded_rgb, PixelType::Float, "coded image before the mosaic, linear RGB, no noise");
  put("psi.exr", psi_image(cfg, map), PixelType::Float, "ground-truth Psi (quantised, as imaged), channel Psi");
  put("labels.png", labels_image(cfg, map), cfg.psi_count() > 256 ? PixelType::UInt16 : PixelType::UInt8,
      "Psi class k (Psi = psi_min + k psi_step) stored as k/255");
  put("depth.exr", depth_image(optics, map), PixelType::Float, "depth in metres of the continuous Psi, channel Z, inf = background");
  if (map.invalid > 0) {
    Image v(map.width, map.height, std::vector<std::string>{"Y"});
    for (std::size_t i = 0; i < map.valid.size(); ++i) v.data[i] = map.valid[i] ? 1.0f : 0.0f;
    put("valid.png", v, PixelType::UInt8, "1 where the ground truth is valid");
  }
  if (!cap.preview.empty())
    put("preview.png", linear_to_srgb(cap.preview), PixelType::UInt8, "demosaiced raw (OpenCV edge-aware), sRGB");

  nlohmann::json meta = {
      {"schema", "phasebench.capture/1"},
      {"camera", cfg.to_json()},
      {"seed", seed},
      {"model", to_string(opt.imaging.model)},
      {"noise", opt.noise},
      {"width", map.width},
      {"height", map.height},
      {"psi", psi_summary(cfg, map)},
      {"imaging", {{"fft_layers", cap.stats.fft_layers}, {"direct_layers", cap.stats.direct_layers}, {"pad_px", cap.stats.pad_px}}},
      {"files", files}};
  if (opt.imaging.lowrank_tolerance > 0)  // what the low-rank path promises: |out - exact| <= bound * max|I|
    meta["imaging"].update({{"algorithm", cap.stats.algorithm}, {"psf_basis_tolerance", opt.imaging.lowrank_tolerance},
                            {"continuous_psi", opt.imaging.continuous_psi}, {"psf_basis_components", cap.stats.lowrank_components},
                            {"psf_basis_bound_l1", cap.stats.lowrank_bound}});
  if (opt.imaging.occlusion_group_bins > 1 && opt.imaging.model == BlurModel::Occlusion)
    meta["imaging"].update({{"algorithm", cap.stats.algorithm}, {"occlusion_group_bins", opt.imaging.occlusion_group_bins}});
  if (opt.record_timings)
    meta["timings_s"] = {{"psf", cap.stats.psf_seconds}, {"blur", cap.stats.blur_seconds}, {"sensor", cap.sensor_seconds}};
  for (auto it = extra.begin(); it != extra.end(); ++it) meta[it.key()] = it.value();
  write_text_atomic(dir / "meta.json", meta.dump(1) + "\n");
  return meta;
}

}  // namespace phasebench::simulate
