#include "phasebench/render/render.h"

#include <spdlog/spdlog.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <optional>

#include "phasebench/core/atomic_file.h"
#include "phasebench/core/error.h"
#include "phasebench/core/folder_lock.h"
#include "phasebench/core/image_io.h"
#include "phasebench/core/json_fields.h"
#include "phasebench/core/progress.h"
#include "phasebench/core/rng.h"
#include "phasebench/core/sha256.h"
#include "phasebench/render/postprocess.h"
#include "phasebench/core/shell.h"
#include "phasebench/simulate/capture.h"
#include "phasebench/simulate/dataset.h"
#include "phasebench/simulate/optics.h"
#include "phasebench/simulate/psi_map.h"

namespace phasebench::render {
namespace fs = std::filesystem;
using nlohmann::json;

RenderPreset render_preset(const std::string& name) {
  // Samples are few because the frame is denoised with the render's albedo, normal and depth
  // (render/postprocess.h); the field of view is the "dataset" camera of the README's render section.
  if (name == "quick") return {"quick", 256, 128, 16, 8, 40.0};
  if (name == "tauagent") return {"tauagent", 1024, 512, 16, 14, 40.0};
  // The FCN's training scenes (methods/fcn): many mid-sized frames rather than a few sharp ones.
  if (name == "fcn") return {"fcn", 512, 256, 16, 12, 40.0};
  throw UsageError("--preset: expected quick, tauagent or fcn, got \"" + name + "\"");
}

std::vector<fs::path> default_texture_dirs() {
  std::vector<fs::path> dirs = {simulate::shared_data_dir() / "natural"};
  // Debian packages with textures under a licence that allows it (scripts/install-deps.sh): the
  // GIMP patterns of materials (not the sky, water and legacy synthetic ones), MyPaint's papers.
  for (const char* d : {"Stone", "Wood", "Fabric", "Animal", "Plant", "Paper"})
    dirs.push_back(fs::path("/usr/share/gimp/2.0/patterns") / d);
  dirs.push_back("/usr/share/mypaint/backgrounds");
  std::vector<fs::path> present;
  for (const auto& d : dirs)
    if (fs::is_directory(d)) present.push_back(d);
  return present;
}

namespace {
fs::path default_script() { return fs::path(PHASEBENCH_SOURCE_DIR) / "scenes" / "phasebench_scene.py"; }

void check_spec(const json& s) {
  if (!s.is_object()) throw UsageError("scene spec: expected a JSON object");
  for (const char* k : {"family", "width", "height", "camera"})
    if (!s.contains(k)) throw UsageError(std::string("scene spec.") + k + ": required");
  const std::string f = s["family"].get<std::string>();
  if (f != "indoor" && f != "outdoor" && f != "plane" && f != "sphere" && f != "emissive")
    throw UsageError("scene spec.family: expected indoor, outdoor, plane, sphere or emissive, got \"" + f + "\"");
  for (const char* k : {"width", "height"})
    if (!s[k].is_number_integer() || s[k].get<int>() < 1 || s[k].get<int>() > 8192)
      throw UsageError(std::string("scene spec.") + k + ": an integer in [1, 8192]");
  if (s.contains("samples") && (!s["samples"].is_number_integer() || s["samples"].get<int>() < 1))
    throw UsageError("scene spec.samples: an integer >= 1");
  if (s.contains("guide_samples") && (!s["guide_samples"].is_number_integer() || s["guide_samples"].get<int>() < 0))
    throw UsageError("scene spec.guide_samples: an integer >= 0");
  if (s.contains("filter_width_px") && (!s["filter_width_px"].is_number() || !(s["filter_width_px"].get<double>() >= 0.01) ||
                                        s["filter_width_px"].get<double>() > 10))
    throw UsageError("scene spec.filter_width_px: a number in [0.01, 10] (Cycles' pixel filter width in pixels)");
  if (s.contains("depth_pass")) {
    if (!s["depth_pass"].is_string() || (s["depth_pass"] != "colour" && s["depth_pass"] != "separate"))
      throw UsageError("scene spec.depth_pass: \"colour\" (the point-sampled colour render's own depth pass) or \"separate\" (a 1-sample depth render)");
    const double fw = s.contains("filter_width_px") ? s["filter_width_px"].get<double>() : 1.5;
    if (s["depth_pass"] == "colour" && fw > 0.01)
      throw UsageError("scene spec.depth_pass: \"colour\" needs a point-sampled colour render (filter_width_px 0.01), got filter_width_px " +
                       std::to_string(fw));
  }
  if (s.contains("adaptive_threshold") && (!s["adaptive_threshold"].is_number() || !(s["adaptive_threshold"].get<double>() >= 0) ||
                                           s["adaptive_threshold"].get<double>() > 1))
    throw UsageError("scene spec.adaptive_threshold: a number in [0, 1] (0: off)");
  if (s.contains("denoise_filter")) {
    const json& d = s["denoise_filter"];
    if (!d.is_object()) throw UsageError("scene spec.denoise_filter: an object (diameter_px, sigma_space_px, sigma_guide, depth_weight)");
    for (const auto& [k, v] : d.items()) {
      const std::string field = "scene spec.denoise_filter." + k;
      if (k == "diameter_px") {
        if (!v.is_number_integer() || v.get<int>() < 1 || v.get<int>() > 99) throw UsageError(field + ": an integer in [1, 99]");
      } else if (k == "sigma_space_px" || k == "sigma_guide" || k == "depth_weight") {
        if (!v.is_number() || !(v.get<double>() >= 0) || v.get<double>() > 1000 || (k != "depth_weight" && v.get<double>() <= 0))
          throw UsageError(field + (k == "depth_weight" ? ": a number in [0, 1000]" : ": a number in (0, 1000]"));
      } else {
        throw UsageError(field + ": unknown key (diameter_px, sigma_space_px, sigma_guide, depth_weight)");
      }
    }
  }
  if (s.contains("light_passes") && !s["light_passes"].is_boolean()) throw UsageError("scene spec.light_passes: true or false");
  if (s.contains("adaptive_min_samples") && (!s["adaptive_min_samples"].is_number_integer() || s["adaptive_min_samples"].get<int>() < 0))
    throw UsageError("scene spec.adaptive_min_samples: an integer >= 0");
  for (const char* k : {"focal_length_mm", "sensor_width_mm"})
    if (!s["camera"].contains(k) || !s["camera"][k].is_number() || s["camera"][k].get<double>() <= 0)
      throw UsageError(std::string("scene spec.camera.") + k + ": a positive number");
  if (s.contains("layout")) {
    const std::vector<std::string> ok = f == "indoor"    ? std::vector<std::string>{"pictures", "bookcase", "kitchen", "window"}
                                        : f == "outdoor" ? std::vector<std::string>{"garden", "street", "woodland", "yard"}
                                                         : std::vector<std::string>{};
    if (!s["layout"].is_string() || std::find(ok.begin(), ok.end(), s["layout"].get<std::string>()) == ok.end())
      throw UsageError("scene spec.layout: expected one of the " + f + " layouts (indoor: pictures, bookcase, kitchen, window; "
                       "outdoor: garden, street, woodland, yard)");
  }
  if (s.contains("material")) {
    static const std::vector<std::string> fam = {"wood", "marble", "stone", "brick", "tiles", "concrete", "fabric", "leather", "bark",
                                                 "foliage", "soil", "grass", "gravel", "painted", "metal", "plastic", "paper", "photo"};
    if (f != "plane" || !s["material"].is_string() || std::find(fam.begin(), fam.end(), s["material"].get<std::string>()) == fam.end())
      throw UsageError("scene spec.material: a material family (wood, marble, stone, ...) of family plane");
  }
  if (s.contains("exposure") && !(s["exposure"].is_string() && (s["exposure"] == "auto" || s["exposure"] == "none")))
    throw UsageError("scene spec.exposure: expected \"auto\" or \"none\"");
  if (s.contains("denoise") && !s["denoise"].is_boolean()) throw UsageError("scene spec.denoise: true or false");
  if (s.contains("texture_dirs")) {
    if (!s["texture_dirs"].is_array()) throw UsageError("scene spec.texture_dirs: an array of folders");
    for (std::size_t i = 0; i < s["texture_dirs"].size(); ++i) {
      const auto& d = s["texture_dirs"][i];
      const std::string field = "scene spec.texture_dirs[" + std::to_string(i) + "]";
      if (!d.is_string() || !fs::is_directory(d.get<std::string>())) throw UsageError(field + ": not a folder");
      if (simulate::is_evaluation_only(d.get<std::string>()))
        throw UsageError(field + ": " + d.get<std::string>() + " holds evaluation-only images (../shared/data/README.md): never a texture of a render");
    }
  }
  if (f == "plane" && !(s.contains("distance_m") && s["distance_m"].is_number() && s["distance_m"].get<double>() > 0))
    throw UsageError("scene spec.distance_m: a positive number (family plane)");
}
}  // namespace

json preset_scene_spec(const RenderPreset& p, const simulate::CameraConfig& cam, int index, std::uint64_t seed,
                       const RenderOptions& opt) {
  const simulate::Optics optics(cam);
  const std::uint64_t s = derive_seed(seed, std::uint64_t(index));
  const double far = optics.far_limit_m();
  json textures = json::array();
  if (!opt.image_dir.empty()) textures.push_back(opt.image_dir.string());
  else
    for (const auto& d : default_texture_dirs()) textures.push_back(d.string());
  // "dataset" view (README, render section): a p.fov_deg-wide render camera, the scene at real
  // scale so its depths fill the coded camera's working range; 0 renders through the coded camera.
  const double fov_deg = opt.physical_view ? 0.0 : p.fov_deg;
  const double sensor_w_mm = fov_deg > 0 ? 2.0 * cam.focal_length_mm * std::tan(fov_deg * M_PI / 360.0)
                                           : cam.sensor.pixel_pitch_um * 1e-3 * cam.sensor.width_px;
  json spec = {{"family", index % 2 == 0 ? "indoor" : "outdoor"},
          {"view", fov_deg > 0 ? "dataset" : "physical"},
          {"exposure", "auto"},
          {"denoise", opt.denoise},
          {"texture_dirs", textures},
          {"seed", s % 2147483647},
          {"width", p.width},
          {"height", p.height},
          {"samples", opt.samples > 0 ? opt.samples : p.samples},
          {"guide_samples", opt.guide_samples >= 0 ? opt.guide_samples : p.guide_samples},
          {"filter_width_px", opt.filter_width_px > 0 ? opt.filter_width_px : p.filter_width_px},
          {"objects", p.objects},
          {"threads", opt.threads},
          // Light-path limits that pay on CPU (measured: README, render section): two diffuse
          // bounces light a room's corners; one glossy bounce keeps reflections of the scene.
          {"max_bounces", 3},
          {"diffuse_bounces", 2},
          {"glossy_bounces", 1},
          {"camera", {{"focal_length_mm", cam.focal_length_mm}, {"sensor_width_mm", sensor_w_mm}}},
          {"near_m", 0.9 * optics.near_limit_m()},
          {"far_m", std::isfinite(far) ? 1.2 * far : 4.0}};
  if (opt.render_seed >= 0) spec["render_seed"] = opt.render_seed % 2147483647;
  // The filter is part of the spec, so a set rendered with other settings is not taken as finished.
  if (opt.denoise) {
    spec["denoise_filter"] = denoise_filter_json(DenoiseOptions{});
  }
  if (opt.light_passes) spec["light_passes"] = true;
  if (opt.adaptive_threshold > 0) {
    spec["adaptive_threshold"] = opt.adaptive_threshold;
    spec["adaptive_min_samples"] = opt.adaptive_min_samples;
  }
  return spec;
}

json denoise_filter_json(const DenoiseOptions& d) {
  return {{"diameter_px", d.diameter_px}, {"sigma_space_px", d.sigma_space_px}, {"sigma_guide", d.sigma_guide},
          {"depth_weight", d.depth_weight}};
}

DenoiseOptions denoise_options_of(const json& spec) {
  DenoiseOptions d;
  if (!spec.contains("denoise_filter")) return d;
  const json& f = spec["denoise_filter"];
  d.diameter_px = f.value("diameter_px", d.diameter_px);
  d.sigma_space_px = f.value("sigma_space_px", d.sigma_space_px);
  d.sigma_guide = f.value("sigma_guide", d.sigma_guide);
  d.depth_weight = f.value("depth_weight", d.depth_weight);
  return d;
}

std::optional<LightPasses> read_light_passes(const fs::path& dir) {
  const char* names[] = {"diffdir_render.exr", "diffind_render.exr", "diffcol_render.exr",
                         "glossdir_render.exr", "glossind_render.exr", "glosscol_render.exr"};
  for (const char* n : names)
    if (!fs::exists(dir / n)) return std::nullopt;
  auto rd = [&](int i) { return read_image(dir / names[i], ReadOptions{{"R", "G", "B"}}); };
  return LightPasses{rd(0), rd(1), rd(2), rd(3), rd(4), rd(5)};
}

json postprocess_render(Image& rgb, const Image* albedo, const Image* normal, const LightPasses* light, const Image& z,
                        const json& spec, const DenoiseOptions& denoise) {
  const auto tp = std::chrono::steady_clock::now();
  json post = {{"denoised", false}};
  if (albedo && normal) {
    if (spec.value("denoise", false)) {
      const bool by_path = light && denoise.light_paths;
      rgb = by_path ? denoise_light_paths(rgb, *light, *normal, z, denoise) : denoise_with_guides(rgb, *albedo, *normal, z, denoise);
      post["denoised"] = true;
      post["denoiser"] = by_path ? "light paths" : "combined";
      post["denoise_filter"] = denoise_filter_json(denoise);
    }
    post["textureless_fraction"] = textureless_fraction(*albedo, z);
    post["textureless_rule"] = "albedo luma std < 0.004 over 15x15 px, share of pixels with depth < 1e9";
  }
  const Exposure ex = spec.value("exposure", "none") == "auto" ? auto_expose(rgb) : exposure_stats(rgb);
  post["exposure_scale"] = ex.scale;
  post["clipped_fraction"] = ex.clipped_fraction;
  post["black_fraction"] = ex.black_fraction;
  post["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - tp).count();
  return post;
}

json redenoise_scene(const fs::path& scene, const fs::path& out, const DenoiseOptions& denoise) {
  const fs::path passes = scene / "passes";
  for (const char* f : {"rgb_render.exr", "albedo_render.exr", "normal_render.exr"})
    if (!fs::exists(passes / f))
      throw UsageError("--scene: " + (passes / f).string() + " missing (render the set with --keep-passes)");
  if (!fs::exists(scene / "meta.json") || !fs::exists(scene / "depth.exr")) throw UsageError("--scene: " + scene.string() + " is not a finished render");
  if (fs::weakly_canonical(scene) == fs::weakly_canonical(out)) throw UsageError("--out: must differ from --scene (the render is kept)");
  json meta = load_json_file((scene / "meta.json").string());
  Image rgb = read_image(passes / "rgb_render.exr", ReadOptions{{"R", "G", "B"}});
  for (float& v : rgb.data) v = std::max(v, 0.0f);
  const Image albedo = read_image(passes / "albedo_render.exr", ReadOptions{{"R", "G", "B"}});
  const Image normal = read_image(passes / "normal_render.exr", ReadOptions{{"R", "G", "B"}});
  const Image z = read_image(scene / "depth.exr", ReadOptions{{"Z"}});
  const auto light = read_light_passes(passes);
  json post = postprocess_render(rgb, &albedo, &normal, light ? &*light : nullptr, z, meta["spec"], denoise);
  json options = denoise_filter_json(denoise);
  options.update({{"albedo_floor", denoise.albedo_floor}, {"light_paths", denoise.light_paths},
                  {"direct_diameter_px", denoise.direct_diameter_px}, {"direct_sigma_space_px", denoise.direct_sigma_space_px},
                  {"direct_sigma_guide", denoise.direct_sigma_guide}});
  post["denoise_options"] = options;
  fs::create_directories(out);
  write_image(out / "rgb.exr", rgb);
  fs::copy_file(scene / "depth.exr", out / "depth.exr", fs::copy_options::overwrite_existing);
  if (fs::exists(scene / "albedo.exr")) fs::copy_file(scene / "albedo.exr", out / "albedo.exr", fs::copy_options::overwrite_existing);
  write_image(out / "preview.png", linear_to_srgb(rgb));
  meta["post"] = post;
  meta["redenoised_from"] = scene.string();
  write_text_atomic(out / "meta.json", meta.dump(1) + "\n");
  return post;
}

json render_scene(const json& spec, const fs::path& dir, const RenderOptions& opt, const simulate::CameraConfig* camera) {
  check_spec(spec);
  if (!command_exists(opt.blender))
    throw UsageError("blender not found (\"" + opt.blender + "\"): install Debian's blender (scripts/install-deps.sh) or pass --blender PATH");
  const fs::path script = opt.script.empty() ? default_script() : opt.script;
  if (!fs::exists(script)) throw UsageError("scene script " + script.string() + " not found");
  fs::create_directories(dir);
  const fs::path work = dir / ".work";
  fs::remove_all(work);
  fs::create_directories(work);
  write_text_atomic(dir / "spec.json", spec.dump(1) + "\n");
  const auto t0 = std::chrono::steady_clock::now();
  const std::string cmd = "timeout --kill-after=10 " + std::to_string(int(opt.timeout_s)) + " " + shell_quote(opt.blender) +
                          " -b --factory-startup --python " + shell_quote(script.string()) + " -- --spec " +
                          shell_quote((dir / "spec.json").string()) + " --out " + shell_quote(work.string()) + " > " +
                          shell_quote((dir / "log.txt").string()) + " 2>&1";
  // Blender 3.4 occasionally dies with SIGSEGV while updating shaders (seen once in 24 frames, not
  // reproducible on rerun of the same spec): a crash by a signal is retried, up to 3 attempts; the
  // scene is the same bytes either way (every draw is seeded). A timeout or an error exit is not.
  int rc = 0, attempts = 0;
  for (;;) {
    ++attempts;
    rc = std::system(cmd.c_str());
    const int code = WEXITSTATUS(rc);
    const bool crashed = rc != 0 && code >= 128 && code != 124 && code != 137;
    if (!crashed || attempts >= 3) break;
    spdlog::warn("blender crashed (exit {}) on {}, attempt {} of 3: retrying", code, dir.string(), attempts);
    fs::rename(dir / "log.txt", dir / ("log-crash" + std::to_string(attempts) + ".txt"));
    fs::remove_all(work);
    fs::create_directories(work);
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (rc != 0) {
    const int code = WEXITSTATUS(rc);
    throw Error(std::string(code == 124 ? "blender timed out" : "blender failed (exit " + std::to_string(code) + ")") +
                " on " + dir.string() + ", see " + (dir / "log.txt").string());
  }
  if (!fs::exists(work / "rgb_render.exr") || !fs::exists(work / "depth_render.exr"))
    throw Error("blender wrote no rgb/depth EXR for " + dir.string() + ", see " + (dir / "log.txt").string());
  // Validate and store under the names the dataset builder reads.
  Image rgb = read_image(work / "rgb_render.exr", ReadOptions{{"R", "G", "B"}});
  const Image zr = read_image(work / "depth_render.exr", ReadOptions{{"R"}});
  if (rgb.width != spec["width"].get<int>() || rgb.height != spec["height"].get<int>())
    throw Error("blender rendered " + std::to_string(rgb.width) + "x" + std::to_string(rgb.height) + ", not the spec's size");
  std::size_t background = 0;
  // Cycles may return -1e-9 where a shader's colour arithmetic rounds below zero: that is zero;
  // anything clearly negative or non-finite is a broken scene.
  for (float& v : rgb.data) {
    if (!std::isfinite(v) || v < -1e-4f) throw Error("rendered RGB holds a negative or non-finite value in " + dir.string());
    v = std::max(v, 0.0f);
  }
  Image z(zr.width, zr.height, {"Z"});
  for (std::size_t i = 0; i < z.data.size(); ++i) {
    const float d = zr.data[i];
    if (!std::isfinite(d) || d <= 0) throw Error("rendered depth holds a non-positive or non-finite value in " + dir.string());
    z.data[i] = d;
    background += d >= 1e9f;
  }
  // Post-processing with the render's own guides: denoise, expose, measure the texture.
  json post = {{"denoised", false}};
  if (fs::exists(work / "albedo_render.exr") && fs::exists(work / "normal_render.exr")) {
    const Image albedo = read_image(work / "albedo_render.exr", ReadOptions{{"R", "G", "B"}});
    const Image normal = read_image(work / "normal_render.exr", ReadOptions{{"R", "G", "B"}});
    const auto light = read_light_passes(work);
    post = postprocess_render(rgb, &albedo, &normal, light ? &*light : nullptr, z, spec, denoise_options_of(spec));
    write_image(dir / "albedo.exr", albedo, WriteOptions{PixelType::Half});
  } else {
    post = postprocess_render(rgb, nullptr, nullptr, nullptr, z, spec, DenoiseOptions{});
  }
  write_image(dir / "rgb.exr", rgb);
  write_image(dir / "depth.exr", z);
  write_image(dir / "preview.png", linear_to_srgb(rgb));
  const json info = load_json_file((work / "scene_info.json").string());
  // The raw passes stay with --keep-passes, so the frame can be denoised again (render-denoise).
  fs::remove_all(dir / "passes");
  if (opt.keep_passes) fs::rename(work, dir / "passes");
  else fs::remove_all(work);
  const double f_mm = spec["camera"]["focal_length_mm"], sw_mm = spec["camera"]["sensor_width_mm"];
  const int w = spec["width"], h = spec["height"];
  json meta = {{"schema", "phasebench.render/1"},
               {"spec", spec},
               {"blender_version", info.value("blender_version", "")},
               {"scene", info},
               {"post", post},
               {"render_seconds_total", seconds},
               {"blender_attempts", attempts},
               {"intrinsics", {{"focal_length_mm", f_mm}, {"sensor_width_mm", sw_mm}, {"sensor_height_mm", sw_mm * h / w},
                               {"fx_px", f_mm / sw_mm * w}, {"fy_px", f_mm / sw_mm * w}, {"cx_px", 0.5 * w}, {"cy_px", 0.5 * h},
                               {"width_px", w}, {"height_px", h}}},
               {"clip_m", {spec.value("clip_start_m", 0.05), spec.value("clip_end_m", 1000.0)}},
               {"depth", {{"kind", "planar z (Cycles Depth pass)"}, {"units", "m"}, {"background_value", 1e10},
                          {"background_pixels", background},
                          {"edge_rule", info.value("depth_pass", "separate") == "colour"
                                            ? "the point-sampled colour render's depth pass (each pixel's first sample, filter width 0.01 px): the depth of the surface at its centre"
                                            : "separate 1-sample render with filter width 0.01 px: each pixel holds the depth of the surface at its centre"}}},
               {"files", {{"rgb.exr", "linear RGB (denoised and exposed as meta.post says)"}, {"albedo.exr", "albedo of the first surface (half float)"}, {"depth.exr", "Z in metres"}, {"preview.png", "sRGB (Standard)"},
                          {"spec.json", "the scene spec"}, {"log.txt", "Blender's log"}}}};
  if (camera) meta["psi"] = simulate::psi_summary(*camera, simulate::psi_map_from_depth(simulate::Optics(*camera), z));
  write_text_atomic(dir / "meta.json", meta.dump(1) + "\n");
  return meta;
}

json texture_provenance(const json& texture_dirs) {
  // Where each folder's images come from and under what terms (README, render section).
  auto origin = [](const std::string& d) -> json {
    if (d.find("/gimp/") != std::string::npos)
      return {{"package", "gimp-data (Debian 12)"}, {"licence", "GPL-3+ (debian/copyright, Files: *)"}};
    if (d.find("/mypaint/") != std::string::npos)
      return {{"package", "mypaint-data-extras (Debian 12)"}, {"licence", "CC0-1.0 (backgrounds/ramon, backgrounds/mrmamurk)"}};
    if (d.find("shared/data/natural") != std::string::npos)
      return {{"package", "python3-skimage sample data, via ../shared/data/natural"}, {"licence", "CC0 / public domain (../shared/data/README.md)"}};
    return {{"package", "user-supplied (--images)"}, {"licence", "unknown: record it"}};
  };
  json out = json::array();
  for (const auto& d : texture_dirs) {
    const std::string dir = d.get<std::string>();
    json files = json::array();
    std::error_code ec;
    for (const auto& e : fs::recursive_directory_iterator(dir, ec)) {
      const std::string ext = e.path().extension().string();
      if (e.is_regular_file(ec) && (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".pat"))
        files.push_back(fs::relative(e.path(), dir).generic_string());
    }
    std::sort(files.begin(), files.end());
    json o = origin(dir);
    o["folder"] = dir;
    o["files"] = files;
    out.push_back(o);
  }
  return out;
}

RenderSetReport render_set(const std::string& preset, int count, const fs::path& out, int shard_index, int shard_count,
                           bool resume, const simulate::CameraConfig& cam, const RenderOptions& opt, std::uint64_t seed) {
  const auto t0 = std::chrono::steady_clock::now();
  if (count < 1) throw UsageError("--count: must be >= 1");
  if (shard_count < 1 || shard_index < 0 || shard_index >= shard_count) throw UsageError("--shard: expected I/N with 0 <= I < N");
  const RenderPreset p = render_preset(preset);
  if (!resume && fs::exists(out / "items") && !fs::is_empty(out / "items"))
    throw UsageError(out.string() + " already holds scenes: pass --resume to finish it, or choose an empty folder");
  RenderSetReport rep;
  std::vector<int> mine;
  for (int i = 0; i < count; ++i)
    if (i % shard_count == shard_index) mine.push_back(i);
  Progress progress("render " + preset, mine.size());
  // One process per scene (FolderLock::member, beside the set): two runs whose shards overlap share
  // the work instead of rendering one scene into the same folder at once. A scene another process
  // holds is left to it and waited for at the end, so every scene of this shard is finished (by one
  // of them) when this returns; if that process died, this one renders it.
  std::vector<int> busy;
  const auto do_scene = [&](int i, FolderLock::IfBusy if_busy) {
    char id[32];
    std::snprintf(id, sizeof id, "%s-%04d", preset.c_str(), i);
    const fs::path dir = out / "items" / id;
    const json spec = preset_scene_spec(p, cam, i, seed, opt);
    // The thread count says how a scene was rendered, not what: a set resumed with another --threads
    // keeps its finished scenes.
    const auto what = [](json s) {
      s.erase("threads");
      return s;
    };
    const json wanted = what(spec);
    const auto finished = [&] {
      if (!fs::exists(dir / "meta.json") || !fs::exists(dir / "spec.json")) return false;
      try {
        return what(load_json_file((dir / "spec.json").string())) == wanted;
      } catch (const ConfigError&) {  // a damaged spec.json: the scene is rendered again
        return false;
      }
    };
    const auto skip = [&] {
      ++rep.skipped;
      return true;
    };
    if (finished()) return skip();
    const auto lock = FolderLock::member(out, id, "render", if_busy);
    if (!lock) return false;
    if (finished()) return skip();  // finished by another process since the first look
    fs::remove(dir / "meta.json");
    const json meta = render_scene(spec, dir, opt, &cam);
    spdlog::info("{}: {:.1f} s, {} Psi bins, clamped {:.1f} %", id, meta["render_seconds_total"].get<double>(),
                 meta["psi"]["occupied_bins"].get<int>(), 100 * meta["psi"]["clamped_fraction"].get<double>());
    ++rep.rendered;
    return true;
  };
  for (int i : mine) {
    ++rep.scenes;
    if (!do_scene(i, FolderLock::IfBusy::skip)) {
      busy.push_back(i);
      continue;
    }
    progress.tick();
  }
  for (int i : busy) {
    do_scene(i, FolderLock::IfBusy::wait);
    progress.tick();
  }
  progress.finish();
  // The manifest is written by one process at a time, each from its own scan of what has landed.
  const FolderLock manifest_lock(out, "render manifest", true);
  // Manifest of every finished scene in the folder (all shards that have landed here). Other shards
  // may be rendering into it right now (a Snakemake or Slurm run): only items whose meta.json exists
  // (written last) are listed, and files that vanish mid-scan are skipped. The last shard to finish,
  // or a final `--resume` run over all scenes, writes the complete manifest.
  json files = json::array();
  std::vector<fs::path> all;
  std::error_code ec;
  for (const auto& item : fs::directory_iterator(out / "items", ec)) {
    if (!fs::exists(item.path() / "meta.json")) continue;
    for (const auto& e : fs::directory_iterator(item.path(), ec))
      if (e.is_regular_file(ec) && e.path().extension() != ".tmp" && e.path().filename().string().find(".tmp") == std::string::npos)
        all.push_back(e.path());
  }
  // Where the textures come from, listed in the manifest like every other file of the set.
  if (!mine.empty()) {
    const json spec0 = preset_scene_spec(p, cam, mine.front(), seed, opt);
    write_text_atomic(out / "texture-provenance.json",
                      json{{"schema", "phasebench.texture-provenance/1"}, {"sources", texture_provenance(spec0["texture_dirs"])}}.dump(1) + "\n");
  }
  if (fs::exists(out / "texture-provenance.json")) all.push_back(out / "texture-provenance.json");
  std::sort(all.begin(), all.end());
  json scenes = json::array(), train = json::array();
  for (const auto& f : all) {
    const std::string rel = fs::relative(f, out).generic_string();
    const auto bytes = fs::file_size(f, ec);
    if (ec) continue;  // removed since the scan
    files.push_back({{"path", rel}, {"bytes", bytes}, {"sha256", sha256_file(f)}});
    if (f.filename() == "meta.json") {
      // TAUAgent's split, by scene: 7 of every 10 scene indices train, the rest validate.
      const std::string id = f.parent_path().filename().string();
      const auto dash = id.rfind('-');
      const int index = dash == std::string::npos ? 0 : std::atoi(id.c_str() + dash + 1);
      (index % 10 < 7 ? train : scenes).push_back(id);
    }
  }
  write_text_atomic(out / "manifest.json", json{{"schema", "phasebench.dataset/1"}, {"kind", "render"}, {"preset", preset},
                                                {"seed", seed}, {"camera", cam.name}, {"count", count},
                                                {"splits", {{"train", train}, {"test", scenes}}}, {"files", files}}
                                                   .dump(1) + "\n");
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return rep;
}

}  // namespace phasebench::render
