#include "phasebench/render/render.h"

#include <spdlog/spdlog.h>
#include <sys/wait.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>

#include "phasebench/core/atomic_file.h"
#include "phasebench/core/error.h"
#include "phasebench/core/image_io.h"
#include "phasebench/core/progress.h"
#include "phasebench/core/rng.h"
#include "phasebench/core/sha256.h"
#include "phasebench/core/shell.h"
#include "phasebench/simulate/capture.h"
#include "phasebench/simulate/dataset.h"
#include "phasebench/simulate/optics.h"
#include "phasebench/simulate/psi_map.h"

namespace phasebench::render {
namespace fs = std::filesystem;
using nlohmann::json;

RenderPreset render_preset(const std::string& name) {
  if (name == "quick") return {"quick", 256, 128, 32, 10};
  // 128 samples: render noise 2.6 DN (8-bit linear) against the sensor's 3 DN (README, render section).
  if (name == "tauagent") return {"tauagent", 1024, 512, 128, 16};
  // The FCN's training scenes (methods/fcn): many mid-sized frames rather than a few sharp ones;
  // render noise is imaged with the scene (it blurs like texture), so 32 samples suffice.
  if (name == "fcn") return {"fcn", 512, 256, 32, 14};
  throw UsageError("--preset: expected quick, tauagent or fcn, got \"" + name + "\"");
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
  for (const char* k : {"focal_length_mm", "sensor_width_mm"})
    if (!s["camera"].contains(k) || !s["camera"][k].is_number() || s["camera"][k].get<double>() <= 0)
      throw UsageError(std::string("scene spec.camera.") + k + ": a positive number");
  if (f == "plane" && !(s.contains("distance_m") && s["distance_m"].is_number() && s["distance_m"].get<double>() > 0))
    throw UsageError("scene spec.distance_m: a positive number (family plane)");
}
}  // namespace

json preset_scene_spec(const RenderPreset& p, const simulate::CameraConfig& cam, int index, std::uint64_t seed,
                       const RenderOptions& opt) {
  const simulate::Optics optics(cam);
  const std::uint64_t s = derive_seed(seed, std::uint64_t(index));
  const double far = optics.far_limit_m();
  return {{"family", index % 2 == 0 ? "indoor" : "outdoor"},
          {"seed", s % 2147483647},
          {"width", p.width},
          {"height", p.height},
          {"samples", p.samples},
          {"objects", p.objects},
          {"threads", opt.threads},
          {"image_dir", (opt.image_dir.empty() ? simulate::shared_data_dir() / "natural" : opt.image_dir).string()},
          {"camera", {{"focal_length_mm", cam.focal_length_mm}, {"sensor_width_mm", cam.sensor.pixel_pitch_um * 1e-3 * cam.sensor.width_px}}},
          {"near_m", 0.9 * optics.near_limit_m()},
          {"far_m", std::isfinite(far) ? 1.2 * far : 4.0}};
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
  const int rc = std::system(cmd.c_str());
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
  for (float v : rgb.data)
    if (!std::isfinite(v) || v < 0) throw Error("rendered RGB holds a negative or non-finite value in " + dir.string());
  Image z(zr.width, zr.height, {"Z"});
  for (std::size_t i = 0; i < z.data.size(); ++i) {
    const float d = zr.data[i];
    if (!std::isfinite(d) || d <= 0) throw Error("rendered depth holds a non-positive or non-finite value in " + dir.string());
    z.data[i] = d;
    background += d >= 1e9f;
  }
  write_image(dir / "rgb.exr", rgb);
  write_image(dir / "depth.exr", z);
  write_image(dir / "preview.png", linear_to_srgb(rgb));
  const json info = json::parse(read_text_file(work / "scene_info.json"));
  fs::remove_all(work);
  const double f_mm = spec["camera"]["focal_length_mm"], sw_mm = spec["camera"]["sensor_width_mm"];
  const int w = spec["width"], h = spec["height"];
  json meta = {{"schema", "phasebench.render/1"},
               {"spec", spec},
               {"blender_version", info.value("blender_version", "")},
               {"scene", info},
               {"render_seconds_total", seconds},
               {"intrinsics", {{"focal_length_mm", f_mm}, {"sensor_width_mm", sw_mm}, {"sensor_height_mm", sw_mm * h / w},
                               {"fx_px", f_mm / sw_mm * w}, {"fy_px", f_mm / sw_mm * w}, {"cx_px", 0.5 * w}, {"cy_px", 0.5 * h},
                               {"width_px", w}, {"height_px", h}}},
               {"clip_m", {spec.value("clip_start_m", 0.05), spec.value("clip_end_m", 1000.0)}},
               {"depth", {{"kind", "planar z (Cycles Depth pass)"}, {"units", "m"}, {"background_value", 1e10},
                          {"background_pixels", background},
                          {"edge_rule", "separate 1-sample render with filter width 0.01 px: each pixel holds the depth of the surface at its centre"}}},
               {"files", {{"rgb.exr", "linear scene-referred RGB"}, {"depth.exr", "Z in metres"}, {"preview.png", "sRGB (Standard)"},
                          {"spec.json", "the scene spec"}, {"log.txt", "Blender's log"}}}};
  if (camera) meta["psi"] = simulate::psi_summary(*camera, simulate::psi_map_from_depth(simulate::Optics(*camera), z));
  write_text_atomic(dir / "meta.json", meta.dump(1) + "\n");
  return meta;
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
  for (int i : mine) {
    char id[32];
    std::snprintf(id, sizeof id, "%s-%04d", preset.c_str(), i);
    const fs::path dir = out / "items" / id;
    const json spec = preset_scene_spec(p, cam, i, seed, opt);
    ++rep.scenes;
    if (fs::exists(dir / "meta.json") && fs::exists(dir / "spec.json") &&
        json::parse(read_text_file(dir / "spec.json")) == spec) {
      ++rep.skipped;
      progress.tick();
      continue;
    }
    fs::remove(dir / "meta.json");
    const json meta = render_scene(spec, dir, opt, &cam);
    spdlog::info("{}: {:.1f} s, {} Psi bins, clamped {:.1f} %", id, meta["render_seconds_total"].get<double>(),
                 meta["psi"]["occupied_bins"].get<int>(), 100 * meta["psi"]["clamped_fraction"].get<double>());
    ++rep.rendered;
    progress.tick();
  }
  progress.finish();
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
  std::sort(all.begin(), all.end());
  json scenes = json::array();
  for (const auto& f : all) {
    const std::string rel = fs::relative(f, out).generic_string();
    const auto bytes = fs::file_size(f, ec);
    if (ec) continue;  // removed since the scan
    files.push_back({{"path", rel}, {"bytes", bytes}, {"sha256", sha256_file(f)}});
    if (f.filename() == "meta.json") scenes.push_back(f.parent_path().filename().string());
  }
  write_text_atomic(out / "manifest.json", json{{"schema", "phasebench.dataset/1"}, {"kind", "render"}, {"preset", preset},
                                                {"seed", seed}, {"camera", cam.name}, {"count", count},
                                                {"splits", {{"train", json::array()}, {"test", scenes}}}, {"files", files}}
                                                   .dump(1) + "\n");
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return rep;
}

}  // namespace phasebench::render
