#pragma once
// The Blender driver: runs scenes/phasebench_scene.py inside Blender (headless, Cycles on CPU) per
// scene spec, checks what it wrote and stores it as the RGBD layout the dataset builder's `images`
// kind reads: items/<scene>/{rgb.exr (linear R,G,B), depth.exr (planar Z in metres, background
// 1e10), preview.png (sRGB), spec.json, log.txt, meta.json (last)} and a manifest.json with SHA-256.
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "phasebench/render/postprocess.h"
#include "phasebench/simulate/camera.h"

namespace phasebench::render {

struct RenderPreset {
  std::string name;
  int width = 256, height = 128, samples = 16, objects = 12;
  double fov_deg = 40;  // render camera's horizontal field of view ("dataset" view); 0: the coded camera's own
  int guide_samples = 0;  // samples of the albedo/normal guide pass (0: guides from the colour render)
  // Cycles' pixel filter width. 0.01 px: every sample at the pixel's centre (point sampling, as the
  // depth pass), so a pixel holds one surface and its albedo carries no sampling noise; the coded
  // camera's PSF integrates the pixel area itself (camera psf.pixel_integration).
  double filter_width_px = 0.01;
};
RenderPreset render_preset(const std::string& name);  // "quick", "tauagent" or "fcn"

struct RenderOptions {
  std::string blender = "blender";
  std::filesystem::path script;  // default: the source tree's scenes/phasebench_scene.py
  double timeout_s = 900;
  int threads = 2;
  std::filesystem::path image_dir;  // photographic textures (default: default_texture_dirs(); evaluation-only folders are refused)
  int samples = 0;                  // > 0: overrides the preset's Cycles samples (a many-sample reference)
  int guide_samples = -1;           // >= 0: overrides the preset's guide-pass samples
  double filter_width_px = 0;       // > 0: overrides the preset's pixel filter width
  long long render_seed = -1;       // >= 0: Cycles' sampling seed, the scene unchanged (noise measurements)
  bool physical_view = false;       // render through the coded camera itself (its 4.6 deg view), not the preset's fov_deg
  double adaptive_threshold = 0;    // > 0: Cycles' adaptive sampling, `samples` the most a pixel gets
  int adaptive_min_samples = 0;     // with it: the fewest (0: Cycles' automatic choice)
  bool denoise = true;              // false: the frame as Cycles rendered it (a many-sample reference)
  bool light_passes = false;        // render the light-path passes and denoise by light path
  bool keep_passes = false;         // keep Blender's raw passes in <scene>/passes/ (for redenoise_scene)
};

// Folders of photographic textures that exist here: ../shared/data/natural (scikit-image, CC0), the
// GIMP material patterns (gimp-data, GPL-3+) and MyPaint's papers (mypaint-data-extras, CC0).
std::vector<std::filesystem::path> default_texture_dirs();

// The spec of scene `index` of a preset: family (indoor / outdoor alternate), seed, resolution,
// samples, the camera's lens and sensor width, and the camera's working range in metres.
nlohmann::json preset_scene_spec(const RenderPreset& p, const simulate::CameraConfig& cam, int index, std::uint64_t seed,
                                 const RenderOptions& opt);

// The post-processing of a raw Cycles frame (in place): denoised with the guides when the spec
// asks and albedo and normal exist, exposed as the spec says; returns meta.json's "post".
nlohmann::json postprocess_render(Image& rgb, const Image* albedo, const Image* normal, const LightPasses* light,
                                  const Image& z, const nlohmann::json& spec, const DenoiseOptions& denoise);

// A spec's "denoise_filter" (diameter_px, sigma_space_px, sigma_guide, depth_weight) and back,
// over the defaults of DenoiseOptions.
nlohmann::json denoise_filter_json(const DenoiseOptions& d);
DenoiseOptions denoise_options_of(const nlohmann::json& spec);

// Denoises a render kept with its raw passes (RenderOptions::keep_passes) again with other filter
// settings into `out` (rgb.exr, depth.exr, albedo.exr, preview.png, meta.json): the denoiser's
// parameters compared on the same Cycles samples. Returns the new "post".
nlohmann::json redenoise_scene(const std::filesystem::path& scene, const std::filesystem::path& out, const DenoiseOptions& denoise);

// Renders one spec into `dir` (created), validates it and writes meta.json last. Throws UsageError
// for a missing Blender or a bad spec, Error when Blender fails (the log is kept in dir/log.txt).
nlohmann::json render_scene(const nlohmann::json& spec, const std::filesystem::path& dir, const RenderOptions& opt,
                            const simulate::CameraConfig* camera = nullptr);

// Package and licence of each texture folder, with its files: written beside a rendered set as
// texture-provenance.json.
nlohmann::json texture_provenance(const nlohmann::json& texture_dirs);

struct RenderSetReport {
  int scenes = 0, rendered = 0, skipped = 0;
  double seconds = 0;
};
// Scenes [0, count) of a preset whose index % shard_count == shard_index; finished ones (meta.json
// present) are skipped when `resume`, otherwise a non-empty folder is an error. Writes manifest.json.
RenderSetReport render_set(const std::string& preset, int count, const std::filesystem::path& out, int shard_index,
                           int shard_count, bool resume, const simulate::CameraConfig& cam, const RenderOptions& opt,
                           std::uint64_t seed);

}  // namespace phasebench::render
