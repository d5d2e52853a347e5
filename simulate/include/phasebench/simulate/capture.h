#pragma once
// One simulated capture end to end: all-in-focus linear RGB + Psi map -> coded image -> Bayer
// mosaic -> noise, clipping and quantisation -> demosaiced preview, and the files it is stored as.
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "phasebench/core/image.h"
#include "phasebench/simulate/imaging.h"
#include "phasebench/simulate/psi_map.h"
#include "phasebench/simulate/sensor.h"

namespace phasebench::simulate {

struct CaptureOptions {
  ImagingOptions imaging;
  bool noise = true;           // false: clipping and quantisation only
  bool raw_exr = false;        // also write raw.exr (float) beside raw.png
  bool write_preview = true;
  bool write_aif = true;       // aif.exr: the all-in-focus input, the restoration ground truth
  bool record_timings = true;  // false keeps meta.json byte-identical across runs (datasets)
};

struct Capture {
  Image coded_rgb;  // linear, before the mosaic
  Image raw;        // mosaic after noise and quantisation, values k / (2^bits - 1)
  Image preview;    // demosaiced raw, linear
  Image aif;        // the all-in-focus input (when write_aif)
  ImagingStats stats;
  double sensor_seconds = 0;
};

// `sensor` is passed on its own (not read from the PSF cache's camera) so that a capture with other
// noise, bit depth or CFA reuses the cached PSFs of the same optics.
Capture simulate_capture(const Image& rgb_linear, const PsiMap& map, PsfCache& psfs, const Sensor& sensor,
                         const CaptureOptions& opt, std::uint64_t seed);

// Writes raw.png (16-bit mosaic), aif.exr, coded_rgb.exr, psi.exr, labels.png, depth.exr, valid.png (when
// some pixels are invalid), preview.png (sRGB) and, last, meta.json (what made them and what they
// hold). `extra` is merged into meta.json. Every file is written atomically. Returns meta.json.
nlohmann::json write_capture(const std::filesystem::path& dir, const Capture& cap, const PsiMap& map,
                             const Optics& optics, const CaptureOptions& opt, std::uint64_t seed,
                             const nlohmann::json& extra = {});

// Psi statistics of a map for meta.json: histogram of occupied bins, clamped and background counts.
nlohmann::json psi_summary(const CameraConfig& cfg, const PsiMap& map);

// Labels image: class index k stored as k / 255 in 8-bit PNG (k / 65535 in 16-bit when > 255 bins).
Image labels_image(const CameraConfig& cfg, const PsiMap& map);

}  // namespace phasebench::simulate
