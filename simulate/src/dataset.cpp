#include "phasebench/simulate/dataset.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <set>

#include "phasebench/core/atomic_file.h"
#include "phasebench/core/folder_lock.h"
#include "phasebench/core/error.h"
#include "phasebench/core/image_io.h"
#include "phasebench/core/json_fields.h"
#include "phasebench/core/npy.h"
#include "phasebench/core/progress.h"
#include "phasebench/core/rng.h"
#include "phasebench/core/sha256.h"
#include "phasebench/simulate/capture.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace phasebench::simulate {

fs::path shared_data_dir() {
  if (const char* e = std::getenv("PHASEBENCH_SHARED_DATA")) return e;
  return PHASEBENCH_SHARED_DATA_DEFAULT;
}

fs::path resolve_source(const std::string& s) {
  if (s.rfind("shared:", 0) == 0) return shared_data_dir() / s.substr(7);
  return s;
}

bool is_evaluation_only(const fs::path& p) {
  std::error_code ec;
  const fs::path kodak = fs::weakly_canonical(shared_data_dir() / "kodak", ec), q = fs::weakly_canonical(p, ec);
  return std::mismatch(kodak.begin(), kodak.end(), q.begin(), q.end()).first == kodak.end();
}

void refuse_evaluation_only_sources(const json& manifest, const std::string& what) {
  if (!manifest.contains("spec") || !manifest["spec"].contains("sources")) return;
  for (const auto& s : manifest["spec"]["sources"])
    if (s.is_string() && is_evaluation_only(resolve_source(s.get<std::string>())))
      throw UsageError(what + ": its source \"" + s.get<std::string>() +
                       "\" is Kodak, which is for evaluation only (../shared/data/README.md); train on shared:natural");
}

namespace {
bool is_image_file(const fs::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return e == ".png" || e == ".jpg" || e == ".jpeg" || e == ".exr";
}
}  // namespace

std::vector<fs::path> list_images(const fs::path& p) {
  if (!fs::exists(p)) throw UsageError("source " + p.string() + " does not exist");
  if (fs::is_regular_file(p)) return {p};
  std::vector<fs::path> v;
  for (const auto& e : fs::directory_iterator(p))
    if (e.is_regular_file() && is_image_file(e.path())) v.push_back(e.path());
  if (v.empty())  // a render set's items/ folder: one sub-folder per scene
    for (const auto& e : fs::directory_iterator(p))
      if (e.is_directory() && fs::is_regular_file(e.path() / "rgb.exr")) v.push_back(e.path() / "rgb.exr");
  std::sort(v.begin(), v.end());
  return v;
}

// ------------------------------------------------------------------ spec
DatasetSpec parse_dataset_spec(const json& j) {
  if (!j.is_object()) throw ConfigError("dataset spec: expected a JSON object");
  JsonFields f(j, "");
  DatasetSpec s;
  s.kind = f.string("kind", {"patches", "images", "uniform", "planes", "hard"});
  s.name = f.string("name", {}, s.kind);
  json camera_json = "thesis-kowa";
  if (const json* c = f.raw("camera")) {
    camera_json = *c;
    if (c->is_string()) s.camera = load_camera(c->get<std::string>());
    else if (c->is_object()) s.camera = CameraConfig::from_json(*c);
    else config_fail("camera", "must be a preset name, a file path or an object");
  } else {
    s.camera = load_camera("thesis-kowa");
  }
  s.seed = f.unsigned_integer("seed", 1);
  s.model = parse_blur_model(f.string("model", {"linear", "occlusion"}, "occlusion"));
  s.noise = f.boolean("noise", true);
  s.photo_encoding = f.string("photo_encoding", {"srgb", "values"}, "srgb");
  s.psf_basis_tolerance = f.number("psf_basis_tolerance", 0, 0.5, 0.0);
  s.continuous_psi = f.boolean("continuous_psi", false);
  s.occlusion_group_bins = f.integer("occlusion_group_bins", 1, 1000, 1);
  if (s.occlusion_group_bins > 1 && s.model != BlurModel::Occlusion)
    config_fail("occlusion_group_bins", "groups the occlusion model's layers; the linear model has none");
  if (s.psf_basis_tolerance > 0 && s.model != BlurModel::Linear)
    config_fail("psf_basis_tolerance", "the low-rank PSF basis serves the linear model only: set \"model\": \"linear\"");
  if (s.continuous_psi && !(s.psf_basis_tolerance > 0))
    config_fail("continuous_psi", "needs the low-rank PSF basis: set psf_basis_tolerance > 0 (e.g. 1e-4)");
  const double default_fraction = s.kind == "patches" ? 0.8 : s.kind == "images" ? 0.7 : s.kind == "uniform" ? 0.75 : 0.0;
  s.train_fraction = f.number("train_fraction", 0, 1, default_fraction);

  std::vector<std::string> source_names;
  if (const json* src = f.raw("sources")) {
    if (!src->is_array() || src->empty()) config_fail("sources", "must be a non-empty list of folders or files");
    for (std::size_t i = 0; i < src->size(); ++i) {
      if (!(*src)[i].is_string()) config_fail("sources[" + std::to_string(i) + "]", "must be a path string");
      source_names.push_back((*src)[i].get<std::string>());
      const fs::path p = resolve_source(source_names.back());
      if (!fs::exists(p)) config_fail("sources[" + std::to_string(i) + "]", "\"" + source_names.back() + "\" (" + p.string() + ") does not exist");
      s.sources.push_back(p);
    }
  } else if (s.kind == "hard" || s.kind == "planes") {
    source_names = {"shared:kodak"};
    s.sources = {resolve_source(source_names[0])};
  } else {
    config_fail("sources", "is required for kind " + s.kind);
  }

  json r = {{"kind", s.kind}, {"name", s.name}, {"camera", camera_json}, {"seed", s.seed},
            {"model", to_string(s.model)}, {"noise", s.noise}, {"train_fraction", s.train_fraction},
            {"sources", source_names}};
  if (s.psf_basis_tolerance > 0) r["psf_basis_tolerance"] = s.psf_basis_tolerance;  // only when set: older specs keep their identity
  if (s.continuous_psi) r["continuous_psi"] = true;
  if (s.occlusion_group_bins > 1) r["occlusion_group_bins"] = s.occlusion_group_bins;  // only when set, as above
  if (s.photo_encoding != "srgb") r["photo_encoding"] = s.photo_encoding;             // likewise
  // A camera file (not a preset), e.g. a learned FCN mask, can be rewritten under the same name: its
  // content is part of the set's identity, so a set imaged with an older mask is never reused.
  if (camera_json.is_string() && fs::is_regular_file(camera_json.get<std::string>())) r["camera_config"] = s.camera.to_json();
  if (s.kind == "patches") {
    s.patch_px = f.integer("patch_px", 4, 512, 32);
    if (s.patch_px % 2) config_fail("patch_px", "must be even (patches start on a CFA block)");
    s.patches_per_image = f.integer("patches_per_image", 1, 100000, 24);
    s.rotations = f.integer("rotations", 1, 4, 4);
    if (s.rotations == 3) config_fail("rotations", "must be 1, 2 or 4");
    s.min_patch_std = f.number("min_patch_std", 0, 1, 0.01);
    s.psis = f.numbers("psi", -100, 100, std::vector<double>{-4, -3, -2, -1, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10});
    if (s.psis.empty() || s.psis.size() > 255) config_fail("psi", "needs 1 to 255 class values");
    s.context_px = f.integer("context_px", 0, 512, 0);
    if (s.context_px % 2) config_fail("context_px", "must be even (the context starts on a CFA block too)");
    r.update({{"patch_px", s.patch_px}, {"patches_per_image", s.patches_per_image}, {"rotations", s.rotations},
              {"min_patch_std", s.min_patch_std}, {"psi", s.psis}});
    if (s.context_px) r["context_px"] = s.context_px;  // absent when 0: older sets keep their bytes
  } else if (s.kind == "uniform") {
    s.psis = f.numbers("psi", -100, 100, std::vector<double>{8});
    if (s.psis.empty()) config_fail("psi", "needs at least one value");
    r["psi"] = s.psis;
  } else if (s.kind == "images") {
    auto q = f.numbers("quarter_turns", 0, 3, std::vector<double>{0});
    s.quarter_turns.clear();
    for (double v : q) {
      if (v != std::floor(v)) config_fail("quarter_turns", "must be integers 0..3");
      s.quarter_turns.push_back(int(v));
    }
    r["quarter_turns"] = s.quarter_turns;
  } else if (s.kind == "planes") {
    s.layout = f.string("layout", {"random", "strips"}, "random");
    s.scenes = f.integer("scenes", 1, 100000, s.layout == "strips" ? 1 : 8);
    if (s.layout == "strips" && s.scenes != 1) config_fail("scenes", "the strips layout is one scene");
    s.width = f.integer("width", 16, 8192, 768);
    s.height = f.integer("height", 16, 8192, 512);
    s.background_psi = f.number("background_psi", -100, 100, -3);
    s.object_psis = f.numbers("object_psi", -100, 100, std::vector<double>{0, 3, 6, 9});
    r.update({{"scenes", s.scenes}, {"width", s.width}, {"height", s.height}, {"background_psi", s.background_psi},
              {"object_psi", s.object_psis}});
    if (s.layout != "random") r["layout"] = s.layout;  // absent for random: older sets keep their spec
  }
  f.finish();
  s.resolved = r;
  return s;
}

DatasetSpec load_dataset_spec(const fs::path& file) { return parse_dataset_spec(load_json_file(file.string())); }

// ------------------------------------------------------------------ Sintel
Image read_sintel_depth(const fs::path& path) {
  const std::string s = read_text_file(path);
  if (s.size() < 12) throw UsageError("Sintel depth " + path.string() + ": truncated header");
  float tag;
  std::int32_t w, h;
  std::memcpy(&tag, s.data(), 4);
  std::memcpy(&w, s.data() + 4, 4);
  std::memcpy(&h, s.data() + 8, 4);
  if (tag != 202021.25f) throw UsageError("Sintel depth " + path.string() + ": bad tag (not a .dpt file)");
  if (w <= 0 || h <= 0 || w > 100000 || h > 100000) throw UsageError("Sintel depth " + path.string() + ": bad size");
  const std::size_t n = std::size_t(w) * h;
  if (s.size() != 12 + 4 * n) throw UsageError("Sintel depth " + path.string() + ": truncated data");
  Image z(w, h, std::vector<std::string>{"Z"});
  std::memcpy(z.data.data(), s.data() + 12, 4 * n);
  return z;
}

void write_sintel_depth(const fs::path& path, const Image& depth) {
  std::string out(12 + 4 * depth.plane_size(), '\0');
  const float tag = 202021.25f;
  const std::int32_t w = depth.width, h = depth.height;
  std::memcpy(out.data(), &tag, 4);
  std::memcpy(out.data() + 4, &w, 4);
  std::memcpy(out.data() + 8, &h, 4);
  std::memcpy(out.data() + 12, depth.data.data(), 4 * depth.plane_size());
  write_text_atomic(path, out);
}

std::vector<RgbdPair> find_rgbd_pairs(const fs::path& folder) {
  if (!fs::is_directory(folder)) throw UsageError("RGB-D source " + folder.string() + " is not a folder");
  std::vector<RgbdPair> pairs;
  const fs::path depth_root = folder / "depth";
  fs::path img_root = folder / "final";
  if (!fs::is_directory(img_root)) img_root = folder / "clean";
  if (fs::is_directory(depth_root) && fs::is_directory(img_root)) {  // MPI-Sintel
    for (const auto& seq : fs::directory_iterator(depth_root)) {
      if (!seq.is_directory()) continue;
      for (const auto& d : fs::directory_iterator(seq.path())) {
        if (d.path().extension() != ".dpt") continue;
        const fs::path rgb = img_root / seq.path().filename() / (d.path().stem().string() + ".png");
        if (fs::exists(rgb)) pairs.push_back({seq.path().filename().string() + "-" + d.path().stem().string(), rgb, d.path()});
      }
    }
  } else {  // render/ layout: one sub-folder per scene
    for (const auto& e : fs::directory_iterator(folder))
      if (e.is_directory() && fs::exists(e.path() / "rgb.exr") && fs::exists(e.path() / "depth.exr"))
        pairs.push_back({e.path().filename().string(), e.path() / "rgb.exr", e.path() / "depth.exr"});
  }
  std::sort(pairs.begin(), pairs.end(), [](const RgbdPair& a, const RgbdPair& b) { return a.id < b.id; });
  if (pairs.empty())
    throw UsageError("RGB-D source " + folder.string() +
                     " holds no scenes (expected sub-folders with rgb.exr and depth.exr, or an MPI-Sintel final/ + depth/ tree)");
  return pairs;
}

// ------------------------------------------------------------------ building
namespace {
struct Item {
  std::string id, split, source;
  std::function<json(const fs::path& dir, std::uint64_t seed)> build;  // returns extra meta
};

std::string file_id(const fs::path& p) {
  std::string folder = p.parent_path().filename().string();
  return (folder.empty() ? "" : folder + "-") + p.stem().string();
}

// Assigns train/test per source folder in sorted order: the first round(f n) files train.
template <class F>
void for_each_split_source(const DatasetSpec& s, F&& fn) {
  const auto names = s.resolved["sources"].get<std::vector<std::string>>();
  for (std::size_t k = 0; k < s.sources.size(); ++k) {
    const auto files = list_images(s.sources[k]);
    if (files.empty()) config_fail("sources[" + std::to_string(k) + "]", "\"" + names[k] + "\" holds no PNG, JPEG or EXR image");
    const std::size_t ntrain = std::size_t(std::lround(s.train_fraction * double(files.size())));
    for (std::size_t i = 0; i < files.size(); ++i) {
      const std::string shown = fs::is_regular_file(s.sources[k]) ? names[k] : names[k] + "/" + fs::relative(files[i], s.sources[k]).generic_string();
      fn(files[i], shown, i < ntrain ? "train" : "test");
    }
  }
}

// Fits a texture into w x h: a centred-random crop when larger, reflect-tiled when smaller.
Image fit_texture(const Image& src, int w, int h, Rng& rng) {
  const int x0 = src.width > w ? int(rng.below(std::uint64_t(src.width - w + 1))) : 0;
  const int y0 = src.height > h ? int(rng.below(std::uint64_t(src.height - h + 1))) : 0;
  Image out(w, h, 3);
  for (int c = 0; c < 3; ++c)
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        out.at(x, y, c) = src.at(reflect_index(x0 + x, src.width), reflect_index(y0 + y, src.height), c);
  return out;
}

}  // namespace

bool source_is_linear(const fs::path& file) { return read_image_header(file).format == "exr"; }

Image read_source_image(const DatasetSpec& s, const fs::path& file) {
  if (s.photo_encoding == "srgb") return read_linear_rgb(file);
  if (!source_is_linear(file)) return read_rgb_values(file);
  // An EXR holds light, not values: its values are those of its 8-bit sRGB export (what a render
  // saved as PNG and read back by MATLAB's im2double holds), so renders and photographs enter the
  // values space the same way; reading the light itself as values would be silently wrong.
  Image v = linear_to_srgb(read_linear_rgb(file));
  for (auto& x : v.data) x = std::round(x * 255.0f) / 255.0f;
  return v;
}

namespace {
json capture_item(const fs::path& dir, const Image& rgb, const PsiMap& map, const Optics& optics, PsfCache& psfs,
                  const DatasetSpec& s, std::uint64_t seed, bool noise, json extra, const Noise* noise_override = nullptr) {
  CaptureOptions co;
  co.imaging.model = s.model;
  co.imaging.lowrank_tolerance = s.psf_basis_tolerance;
  co.imaging.continuous_psi = s.continuous_psi;
  co.imaging.occlusion_group_bins = s.occlusion_group_bins;
  co.noise = noise;
  co.record_timings = false;
  Sensor sensor = optics.config().sensor;
  if (noise_override) sensor.noise = *noise_override;  // same optics: the cached PSFs serve
  const Capture cap = simulate_capture(rgb, map, psfs, sensor, co, seed);
  if (noise_override) extra["noise_override"] = {{"awgn_sigma_dn", noise_override->awgn_sigma_dn}};
  if (s.photo_encoding != "srgb") extra["photo_encoding"] = s.photo_encoding;  // the harness scores in this space
  write_capture(dir, cap, map, optics, co, seed, extra);
  return extra;
}

std::vector<Item> plan_uniform(const DatasetSpec& s, const Optics& optics, PsfCache& psfs) {
  std::vector<Item> items;
  for_each_split_source(s, [&](const fs::path& file, const std::string& shown, const std::string& split) {
    for (double psi : s.psis) {
      char tag[32];
      std::snprintf(tag, sizeof tag, "psi%+05.1f", psi);
      Item it{file_id(file) + "-" + tag, split, shown, {}};
      it.build = [sp = &s, op = &optics, pp = &psfs, file, psi, shown](const fs::path& dir, std::uint64_t seed) {
        const Image rgb = read_source_image(*sp, file);
        const PsiMap map = constant_psi_map(sp->camera, rgb.width, rgb.height, psi);
        json extra = {{"source", shown}, {"psi_value", psi}};
        if (sp->photo_encoding == "values" && source_is_linear(file)) extra["source_encoding"] = "linear EXR as its 8-bit sRGB values";
        return capture_item(dir, rgb, map, *op, *pp, *sp, seed, sp->noise, extra);
      };
      items.push_back(std::move(it));
    }
  });
  return items;
}

// The images kind's scenes with their source names and splits (per source, sorted: the first
// round(f n) train), the one rule for building and for planned_source_splits.
template <class F>
void for_each_split_pair(const DatasetSpec& s, F&& fn) {
  const auto names = s.resolved["sources"].get<std::vector<std::string>>();
  for (std::size_t k = 0; k < s.sources.size(); ++k) {
    const auto pairs = find_rgbd_pairs(s.sources[k]);
    if (pairs.empty()) config_fail("sources[" + std::to_string(k) + "]", "\"" + names[k] + "\" holds no RGB + depth pair");
    const std::size_t ntrain = std::size_t(std::lround(s.train_fraction * double(pairs.size())));
    for (std::size_t i = 0; i < pairs.size(); ++i) fn(pairs[i], names[k] + "/" + pairs[i].id, i < ntrain ? "train" : "test");
  }
}

std::vector<Item> plan_images(const DatasetSpec& s, const Optics& optics, PsfCache& psfs) {
  std::vector<Item> items;
  for_each_split_pair(s, [&](const RgbdPair& pr, const std::string& shown, const std::string& split) {
      for (int q : s.quarter_turns) {
        Item it{pr.id + "-rot" + std::to_string(q * 90), split, shown, {}};
        it.build = [sp = &s, op = &optics, pp = &psfs, pr, q, shown](const fs::path& dir, std::uint64_t seed) {
          const DatasetSpec& s = *sp;
          const Optics& optics = *op;
          PsfCache& psfs = *pp;
          const Image rgb = rotate90(read_source_image(*sp, pr.rgb), q);
          const Image z = rotate90(pr.depth.extension() == ".dpt" ? read_sintel_depth(pr.depth)
                                                                  : read_scalar_map(pr.depth, {"Z", "Depth", "V", "R"}), q);
          if (z.width != rgb.width || z.height != rgb.height)
            throw UsageError("scene " + pr.id + ": depth and RGB sizes differ");
          PsiMapOptions mo;
          mo.invalid = InvalidDepthPolicy::Mask;  // missing depth is excluded from scoring, never guessed
          const PsiMap map = psi_map_from_depth(optics, z, mo);
          return capture_item(dir, rgb, map, optics, psfs, s, seed, s.noise, {{"source", shown}, {"quarter_turns", q}});
        };
        items.push_back(std::move(it));
      }
  });
  return items;
}

std::vector<fs::path> all_source_files(const DatasetSpec& s) {
  std::vector<fs::path> v;
  for (const auto& src : s.sources)
    for (const auto& f : list_images(src)) v.push_back(f);
  if (v.empty()) throw UsageError("sources hold no images");
  return v;
}

// Fig. 36: vertical strips of equal width, strip k at object_psi[k] with the pixels of source k.
std::vector<Item> plan_strips(const DatasetSpec& s, const Optics& optics, PsfCache& psfs) {
  const auto files = all_source_files(s);
  if (files.size() != s.object_psis.size())
    config_fail("sources", "the strips layout needs one source file per object_psi (" + std::to_string(s.object_psis.size()) + "), got " +
                               std::to_string(files.size()));
  Item it{"strips", "test", "", {}};
  it.build = [sp = &s, op = &optics, pp = &psfs, files](const fs::path& dir, std::uint64_t seed) {
    const DatasetSpec& s = *sp;
    const int W = s.width, H = s.height, n = int(s.object_psis.size()), sw = W / n;
    Image rgb(W, H, 3), psi(W, H, {"Psi"});
    json strips = json::array();
    for (int k = 0; k < n; ++k) {
      const Image tex = read_source_image(*sp, files[std::size_t(k)]);
      const int x0 = k * sw, x1 = k + 1 == n ? W : (k + 1) * sw;
      for (int y = 0; y < H; ++y)
        for (int x = x0; x < x1; ++x) {
          for (int c = 0; c < 3; ++c) rgb.at(x, y, c) = tex.at(reflect_index(x, tex.width), reflect_index(y, tex.height), c);
          psi.at(x, y) = float(s.object_psis[std::size_t(k)]);
        }
      strips.push_back({{"psi", s.object_psis[std::size_t(k)]}, {"source", files[std::size_t(k)].filename().string()}, {"rect", {x0, 0, x1 - x0, H}}});
    }
    const PsiMap map = psi_map_from_psi(s.camera, psi);
    return capture_item(dir, rgb, map, *op, *pp, s, seed, s.noise, {{"strips", strips}});
  };
  return {it};
}

std::vector<Item> plan_planes(const DatasetSpec& s, const Optics& optics, PsfCache& psfs) {
  if (s.layout == "strips") return plan_strips(s, optics, psfs);
  std::vector<Item> items;
  const auto files = all_source_files(s);
  for (int k = 0; k < s.scenes; ++k) {
    Item it{"planes-" + std::to_string(1000 + k).substr(1), "test", "", {}};
    if (k < int(std::lround(s.train_fraction * s.scenes))) it.split = "train";
    it.build = [sp = &s, op = &optics, pp = &psfs, k, files](const fs::path& dir, std::uint64_t seed) {
      const DatasetSpec& s = *sp;
      const Optics& optics = *op;
      PsfCache& psfs = *pp;
      Rng rng(derive_seed(seed, 7));
      const int W = s.width, H = s.height;
      Image rgb = fit_texture(read_source_image(*sp, files[rng.below(files.size())]), W, H, rng);
      Image psi(W, H, 1, float(s.background_psi));
      json planes = json::array({{{"psi", s.background_psi}, {"rect", {0, 0, W, H}}}});
      std::vector<double> order = s.object_psis;
      std::sort(order.begin(), order.end());  // far to near: nearer objects are painted over
      for (double p : order) {
        const int w = std::max(4, int(W * (0.2 + 0.25 * rng.uniform()))), h = std::max(4, int(H * (0.2 + 0.25 * rng.uniform())));
        const int x0 = int(rng.below(std::uint64_t(W - w + 1))), y0 = int(rng.below(std::uint64_t(H - h + 1)));
        const Image tex = fit_texture(read_source_image(*sp, files[rng.below(files.size())]), w, h, rng);
        for (int c = 0; c < 3; ++c)
          for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) rgb.at(x0 + x, y0 + y, c) = tex.at(x, y, c);
        for (int y = 0; y < h; ++y)
          for (int x = 0; x < w; ++x) psi.at(x0 + x, y0 + y) = float(p);
        planes.push_back({{"psi", p}, {"rect", {x0, y0, w, h}}});
      }
      const PsiMap map = psi_map_from_psi(s.camera, psi);
      return capture_item(dir, rgb, map, optics, psfs, s, seed, s.noise, {{"scene", k}, {"planes", planes}});
    };
    items.push_back(std::move(it));
  }
  return items;
}

std::vector<Item> plan_hard(const DatasetSpec& s, const Optics& optics, PsfCache& psfs) {
  std::vector<Item> items;
  const fs::path texture_file = all_source_files(s).front();
  const DatasetSpec* sp = &s;
  const Optics* op = &optics;
  PsfCache* pp = &psfs;
  const CameraConfig cfg = s.camera;
  auto texture = [texture_file, sp](int w, int h) {
    Rng rng(5);
    return fit_texture(read_source_image(*sp, texture_file), w, h, rng);
  };
  auto add = [&](const std::string& id, const std::string& what, std::function<json(const fs::path&, std::uint64_t)> f) {
    items.push_back({"hard-" + id, "test", what, std::move(f)});
  };
  auto constant = [&](const std::string& id, const std::string& what, double psi, int w, int h) {
    add(id, what, [=](const fs::path& dir, std::uint64_t seed) {
      const Image rgb = texture(w, h);
      return capture_item(dir, rgb, constant_psi_map(cfg, w, h, psi), *op, *pp, *sp, seed, sp->noise,
                          {{"case", what}, {"psi_value", psi}});
    });
  };
  constant("psi-min", "Psi at the far end of the range", cfg.psi_min, 96, 64);
  constant("psi-max", "Psi at the near end of the range", cfg.psi_max, 96, 64);
  constant("beyond-far", "Psi 2 beyond the far end (clamped)", cfg.psi_min - 2, 96, 64);
  constant("beyond-near", "Psi 3 beyond the near end (clamped)", cfg.psi_max + 3, 96, 64);
  constant("tiny-1x1", "1x1 image", 4, 1, 1);
  constant("tiny-2x2", "2x2 image (one CFA block)", 4, 2, 2);
  constant("tiny-3x5", "3x5 image", 4, 3, 5);
  constant("odd-37x23", "odd-sized 37x23 image", 4, 37, 23);
  add("sky", "depth map with a background (1e10 m) sky above a near ramp", [=](const fs::path& dir, std::uint64_t seed) {
    const Image rgb = texture(96, 64);
    Image z(96, 64, 1);
    for (int y = 0; y < 64; ++y)
      for (int x = 0; x < 96; ++x) z.at(x, y) = y < 20 ? 1e10f : float(2.0 - 1.4 * (y - 20) / 43.0);
    return capture_item(dir, rgb, psi_map_from_depth(*op, z), *op, *pp, *sp, seed, sp->noise, {{"case", "sky"}});
  });
  add("missing-depth", "depth map with NaN and zero holes (mask policy)", [=](const fs::path& dir, std::uint64_t seed) {
    const Image rgb = texture(96, 64);
    Image z(96, 64, 1, 1.0f);
    for (int y = 10; y < 20; ++y)
      for (int x = 30; x < 50; ++x) z.at(x, y) = (x + y) % 2 ? std::numeric_limits<float>::quiet_NaN() : 0.0f;
    PsiMapOptions mo;
    mo.invalid = InvalidDepthPolicy::Mask;
    return capture_item(dir, rgb, psi_map_from_depth(*op, z, mo), *op, *pp, *sp, seed, sp->noise, {{"case", "missing depth"}});
  });
  add("flat", "a flat grey field (textureless)", [=](const fs::path& dir, std::uint64_t seed) {
    return capture_item(dir, Image(96, 64, 3, 0.5f), constant_psi_map(cfg, 96, 64, 4), *op, *pp, *sp, seed, sp->noise,
                        {{"case", "flat"}});
  });
  add("saturated", "a region four times over full scale (clipped by the sensor)", [=](const fs::path& dir, std::uint64_t seed) {
    Image rgb = texture(96, 64);
    for (int c = 0; c < 3; ++c)
      for (int y = 16; y < 48; ++y)
        for (int x = 24; x < 72; ++x) rgb.at(x, y, c) = 4.0f * rgb.at(x, y, c) + 1.0f;
    return capture_item(dir, rgb, constant_psi_map(cfg, 96, 64, 2), *op, *pp, *sp, seed, sp->noise, {{"case", "saturated"}});
  });
  add("zero-noise", "noise switched off", [=](const fs::path& dir, std::uint64_t seed) {
    return capture_item(dir, texture(96, 64), constant_psi_map(cfg, 96, 64, 6), *op, *pp, *sp, seed, false,
                        {{"case", "zero noise"}});
  });
  add("high-noise", "AWGN sigma 25 DN", [=](const fs::path& dir, std::uint64_t seed) {
    Noise n = cfg.sensor.noise;
    n.awgn_sigma_dn = 25;
    return capture_item(dir, texture(96, 64), constant_psi_map(cfg, 96, 64, 6), *op, *pp, *sp, seed, true,
                        {{"case", "high noise"}}, &n);
  });
  add("thin", "1- and 2-pixel lines at Psi 9 over a background at Psi -3", [=](const fs::path& dir, std::uint64_t seed) {
    Image rgb = texture(96, 64);
    Image psi(96, 64, 1, -3.0f);
    for (int y = 0; y < 64; ++y)
      for (int x = 0; x < 96; ++x) {
        const bool line = x == 20 || x == 40 || x == 41 || y == 32 || (x > 60 && (x - 60) == (y / 2));
        if (line) {
          psi.at(x, y) = 9.0f;
          for (int c = 0; c < 3; ++c) rgb.at(x, y, c) = c == 0 ? 0.9f : 0.1f;
        }
      }
    return capture_item(dir, rgb, psi_map_from_psi(cfg, psi), *op, *pp, *sp, seed, sp->noise, {{"case", "thin structures"}});
  });
  return items;
}

// The patches kind works per source image; its unit writes work/<id>/*.npy, merged at the end.
struct PatchUnit {
  std::string id, split, source;
  fs::path file;
};

void build_patch_unit(const DatasetSpec& s, const Optics& optics, PsfCache& psfs, const PatchUnit& u, int unit_index,
                      const fs::path& dir) {
  const int P = s.patch_px, C = s.context_px, PC = P + 2 * C;
  const Image src = read_source_image(s, u.file);
  std::vector<std::uint16_t> raw16;
  std::vector<std::uint8_t> raw8, labels;
  std::vector<float> psi_v, clean, context;
  std::vector<std::int32_t> clean_index;
  const bool wide = s.camera.sensor.bit_depth > 8;
  const double levels = std::ldexp(1.0, s.camera.sensor.bit_depth) - 1;
  if (src.width >= PC && src.height >= PC) {
    // Positions on even coordinates (the CFA phase of the frame), textured enough, C pixels clear of
    // the border when a clean context is stored.
    Rng rng(derive_seed(s.seed, 1000003ull + std::uint64_t(unit_index)));
    const Image y = luma(src);
    std::vector<std::pair<int, int>> pos;
    for (int attempt = 0; attempt < 50 * s.patches_per_image && int(pos.size()) < s.patches_per_image; ++attempt) {
      const int x0 = C + 2 * int(rng.below(std::uint64_t((src.width - PC) / 2 + 1)));
      const int y0 = C + 2 * int(rng.below(std::uint64_t((src.height - PC) / 2 + 1)));
      double m = 0, m2 = 0;
      for (int yy = 0; yy < P; ++yy)
        for (int xx = 0; xx < P; ++xx) {
          const double v = y.at(x0 + xx, y0 + yy);
          m += v;
          m2 += v * v;
        }
      m /= P * P;
      if (std::sqrt(std::max(0.0, m2 / (P * P) - m * m)) >= s.min_patch_std) pos.push_back({x0, y0});
    }
    const bool symmetric = optics.radially_symmetric();
    ImagingOptions io;
    io.model = s.model;
    io.lowrank_tolerance = s.psf_basis_tolerance;
    io.continuous_psi = s.continuous_psi;
    io.occlusion_group_bins = s.occlusion_group_bins;
    for (std::size_t j = 0; j < pos.size(); ++j) {
      for (int q = 0; q < 4; q += 4 / s.rotations) {
        const Image c = rotate90(crop(src, pos[j].first, pos[j].second, P, P), q);
        clean.insert(clean.end(), c.data.begin(), c.data.end());
      }
      if (C) {
        const Image c = crop(src, pos[j].first - C, pos[j].second - C, PC, PC);
        context.insert(context.end(), c.data.begin(), c.data.end());
      }
    }
    for (std::size_t i = 0; i < s.psis.size(); ++i) {
      const PsiMap map = constant_psi_map(s.camera, src.width, src.height, s.psis[i]);
      const Image coded = form_coded_image(src, map, psfs, io);
      for (int q = 0, qi = 0; q < 4; q += 4 / s.rotations, ++qi) {
        // A radially symmetric PSF commutes with quarter turns; otherwise image the turned scene.
        Image back;
        if (!symmetric && q) {
          const Image turned = rotate90(src, q);
          back = rotate90(form_coded_image(turned, constant_psi_map(s.camera, turned.width, turned.height, s.psis[i]), psfs, io), -q);
        }
        const Image& base = (!symmetric && q) ? back : coded;
        for (std::size_t j = 0; j < pos.size(); ++j) {
          const Image patch = rotate90(crop(base, pos[j].first, pos[j].second, P, P), q);
          Noise n = s.camera.sensor.noise;
          if (!s.noise) n = Noise{0, 0, 0};
          const std::uint64_t key = (std::uint64_t(unit_index) << 40) ^ (std::uint64_t(j) << 16) ^ (std::uint64_t(q) << 8) ^ i;
          const Image r = sensor_readout(mosaic(patch, s.camera.sensor.cfa), n, s.camera.sensor.bit_depth, derive_seed(s.seed, key));
          for (float v : r.data) {
            const auto dn = std::lround(double(v) * levels);
            if (wide) raw16.push_back(std::uint16_t(dn));
            else raw8.push_back(std::uint8_t(dn));
          }
          labels.push_back(std::uint8_t(i));
          psi_v.push_back(float(s.psis[i]));
          clean_index.push_back(std::int32_t(j * std::size_t(s.rotations) + std::size_t(qi)));
        }
      }
    }
  } else {
    spdlog::warn("{}: smaller than a {}x{} patch with its context, skipped", u.source, PC, PC);
  }
  const std::int64_t n = std::int64_t(labels.size()), m = std::int64_t(clean.size() / (3 * std::size_t(P) * P));
  fs::create_directories(dir);
  write_npy(dir / "raw.npy", wide ? make_npy(NpyType::U16, {n, P, P}, raw16) : make_npy(NpyType::U8, {n, P, P}, raw8));
  write_npy(dir / "labels.npy", make_npy(NpyType::U8, {n}, labels));
  write_npy(dir / "psi.npy", make_npy(NpyType::F32, {n}, psi_v));
  write_npy(dir / "clean_index.npy", make_npy(NpyType::I32, {n}, clean_index));
  write_npy(dir / "clean.npy", make_npy(NpyType::F32, {m, 3, P, P}, clean));
  if (C) write_npy(dir / "context.npy", make_npy(NpyType::F32, {std::int64_t(context.size() / (3 * std::size_t(PC) * PC)), 3, PC, PC}, context));
  write_text_atomic(dir / "meta.json", json({{"source", u.source}, {"split", u.split}, {"patches", n}, {"clean", m}}).dump(1) + "\n");
}

void merge_patches(const DatasetSpec& s, const std::vector<PatchUnit>& units, const fs::path& out) {
  const int P = s.patch_px, PC = P + 2 * s.context_px;
  for (const std::string split : {"train", "test"}) {
    NpyArray raw, labels, psi, cidx, clean, context;
    context.type = NpyType::F32;
    std::int64_t nc = 0;
    raw.type = s.camera.sensor.bit_depth > 8 ? NpyType::U16 : NpyType::U8;
    labels.type = NpyType::U8;
    psi.type = NpyType::F32;
    cidx.type = NpyType::I32;
    clean.type = NpyType::F32;
    std::vector<std::int32_t> source_index;
    std::int64_t n = 0, m = 0;
    for (std::size_t k = 0; k < units.size(); ++k) {
      if (units[k].split != split) continue;
      const fs::path d = out / "work" / units[k].id;
      auto append = [&](NpyArray& dst, const char* name) {
        NpyArray a = read_npy(d / name);
        dst.bytes.insert(dst.bytes.end(), a.bytes.begin(), a.bytes.end());
        return a;
      };
      const NpyArray l = append(labels, "labels.npy");
      append(raw, "raw.npy");
      append(psi, "psi.npy");
      NpyArray ci = read_npy(d / "clean_index.npy");
      for (std::size_t i = 0; i < ci.count(); ++i) {
        const std::int32_t v = ci.as<std::int32_t>()[i] + std::int32_t(m);
        const auto* b = reinterpret_cast<const unsigned char*>(&v);
        cidx.bytes.insert(cidx.bytes.end(), b, b + 4);
        source_index.push_back(std::int32_t(k));
      }
      const NpyArray c = append(clean, "clean.npy");
      if (s.context_px) nc += append(context, "context.npy").shape[0];
      n += std::int64_t(l.count());
      m += c.shape[0];
    }
    raw.shape = {n, P, P};
    labels.shape = psi.shape = cidx.shape = {n};
    clean.shape = {m, 3, P, P};
    fs::create_directories(out / "patches");
    write_npy(out / "patches" / (split + "_raw.npy"), raw);
    write_npy(out / "patches" / (split + "_labels.npy"), labels);
    write_npy(out / "patches" / (split + "_psi.npy"), psi);
    write_npy(out / "patches" / (split + "_clean_index.npy"), cidx);
    write_npy(out / "patches" / (split + "_clean.npy"), clean);
    write_npy(out / "patches" / (split + "_source.npy"), make_npy(NpyType::I32, {n}, source_index));
    if (s.context_px) {
      context.shape = {nc, 3, PC, PC};
      write_npy(out / "patches" / (split + "_context.npy"), context);
    }
  }
}

json file_list(const fs::path& root, const std::vector<fs::path>& folders, std::size_t& bytes) {
  std::vector<fs::path> files;
  for (const auto& f : folders)
    if (fs::exists(root / f))
      for (const auto& e : fs::recursive_directory_iterator(root / f))
        if (e.is_regular_file() && e.path().filename().string().find(".tmp") == std::string::npos) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  json list = json::array();
  bytes = 0;
  for (const auto& p : files) {
    const auto size = fs::file_size(p);
    bytes += size;
    list.push_back({{"path", fs::relative(p, root).generic_string()}, {"bytes", size}, {"sha256", sha256_file(p)}});
  }
  return list;
}
// The temporaries of atomic writes (".NAME.tmpPID-N", core/atomic_file) that a killed build leaves.
bool is_temp_file(const fs::path& p) {
  const std::string n = p.filename().string();
  return n.size() > 1 && n[0] == '.' && n.find(".tmp") != std::string::npos;
}
std::size_t sweep_temp_files(const fs::path& root) {
  std::vector<fs::path> stale;
  for (const auto& e : fs::recursive_directory_iterator(root))
    if (e.is_regular_file() && is_temp_file(e.path())) stale.push_back(e.path());
  for (const auto& p : stale) fs::remove(p);
  if (!stale.empty()) spdlog::info("{}: removed {} temporary file(s) left by an interrupted build", root.string(), stale.size());
  return stale.size();
}

// Each finished item's own record (ITEM/record.json, written last): its files' sizes and SHA-256, so
// a resume re-checks the bytes of every item it skips (manifest or not), not only that meta.json exists.
constexpr const char* kItemRecord = "record.json";
json hash_item_files(const fs::path& dir) {
  std::vector<fs::path> files;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file() && e.path().filename() != kItemRecord) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  json list = json::array();
  for (const auto& p : files)
    list.push_back({{"path", fs::relative(p, dir).generic_string()}, {"bytes", fs::file_size(p)}, {"sha256", sha256_file(p)}});
  return list;
}
void record_item(const fs::path& dir) { write_text_atomic(dir / kItemRecord, json({{"files", hash_item_files(dir)}}).dump(1) + "\n"); }
// True when the item's files are exactly those its record lists, byte for byte.
bool item_intact(const fs::path& dir, const std::string& id) {
  const fs::path record = dir / kItemRecord;
  if (!fs::exists(record)) {
    if (fs::exists(dir)) spdlog::warn("item {}: interrupted before it was recorded; rebuilding it", id);
    return false;
  }
  try {
    const json want = load_json_file(record.string())["files"];
    if (hash_item_files(dir) == want) return true;
  } catch (const std::exception&) {
  }
  spdlog::warn("item {}: its files differ from their record (torn or modified); rebuilding it", id);
  return false;
}
}  // namespace

std::vector<SourceSplit> planned_source_splits(const DatasetSpec& s) {
  std::vector<SourceSplit> out;
  const auto canon = [](const fs::path& p) {
    std::error_code ec;
    return fs::weakly_canonical(p, ec);
  };
  if (s.kind == "patches" || s.kind == "uniform") {
    for_each_split_source(s, [&](const fs::path& f, const std::string& shown, const std::string& split) { out.push_back({shown, split, canon(f)}); });
  } else if (s.kind == "images") {
    for_each_split_pair(s, [&](const RgbdPair& pr, const std::string& shown, const std::string& split) {
      out.push_back({shown, split, canon(pr.rgb.parent_path())});
    });
  } else {  // planes, hard: scenes draw on every source, so a source serves each split the set has
    const auto names = s.resolved["sources"].get<std::vector<std::string>>();
    const int scenes = s.kind == "planes" ? s.scenes : 1;
    const int ntrain = int(std::lround(s.train_fraction * scenes));
    for (std::size_t k = 0; k < names.size(); ++k) {
      if (ntrain > 0) out.push_back({names[k], "train", canon(s.sources[k])});
      if (ntrain < scenes) out.push_back({names[k], "test", canon(s.sources[k])});
    }
  }
  return out;
}

void refuse_train_test_overlap(const DatasetSpec& train, const DatasetSpec& held_out, const std::string& what) {
  // By resolved path, component-wise, so "./out/x" and "out/x/" name the same scenes.
  const auto inside = [](const fs::path& a, const fs::path& b) {  // a is b or lies under it
    return std::mismatch(b.begin(), b.end(), a.begin(), a.end()).first == b.end();
  };
  std::vector<SourceSplit> tested;
  for (const auto& e : planned_source_splits(held_out))
    if (e.split == "test") tested.push_back(e);
  for (const auto& e : planned_source_splits(train)) {
    if (e.split != "train") continue;
    for (const auto& t : tested)
      if (inside(e.path, t.path) || inside(t.path, e.path))
        throw UsageError(what + ": \"" + e.source + "\" is trained on in " + train.name + " but held out for testing in " + held_out.name +
                         " (\"" + t.source + "\"); give both sets the same train_fraction over the same scenes");
  }
}

BuildReport build_dataset(const DatasetSpec& s, const fs::path& out, bool wait_if_busy) {
  const auto t0 = std::chrono::steady_clock::now();
  const FolderLock lock(out, "dataset build", wait_if_busy);
  fs::create_directories(out);
  const std::string spec_text = s.resolved.dump(1) + "\n";
  // A folder that holds no item yet (a build that failed before its first item: a missing source,
  // a bad image) takes the corrected spec; one with items keeps them for a resume of its own spec.
  const auto holds_items = [&] {
    for (const char* sub : {"items", "work"})
      if (fs::is_directory(out / sub) && !fs::is_empty(out / sub)) return true;
    return fs::exists(out / "manifest.json");
  };
  if (!fs::exists(out / "spec.json")) {
    write_text_atomic(out / "spec.json", spec_text);
  } else if (read_text_file(out / "spec.json") != spec_text) {
    if (holds_items())
      throw UsageError(out.string() + " holds a build of a different spec (spec.json differs); choose another --out or remove it");
    spdlog::info("{}: replacing the spec of a build that made no item", out.string());
    write_text_atomic(out / "spec.json", spec_text);
  }
  BuildReport rep;
  sweep_temp_files(out);
  if (fs::exists(out / "manifest.json")) {
    spdlog::info("{}: already complete (manifest.json present); run dataset verify to check it", out.string());
    fs::remove_all(out / "work");  // a kill between the manifest and the clean-up leaves this
    const json m = load_json_file((out / "manifest.json").string());
    rep.items = int(m["items"].size());
    rep.skipped = rep.items;
    rep.files = m["files"].size();
    return rep;
  }
  const Optics optics(s.camera);
  PsfCache psfs(optics);
  json manifest_items = json::array();
  json splits = {{"train", json::array()}, {"test", json::array()}};

  if (s.kind == "patches") {
    std::vector<PatchUnit> units;
    for_each_split_source(s, [&](const fs::path& f, const std::string& shown, const std::string& split) {
      units.push_back({file_id(f), split, shown, f});
    });
    rep.items = int(units.size());
    Progress bar("patches " + s.name, units.size());
    for (std::size_t k = 0; k < units.size(); ++k) {
      const fs::path d = out / "work" / units[k].id;
      if (item_intact(d, units[k].id)) {
        ++rep.skipped;
      } else {
        fs::remove_all(d);
        build_patch_unit(s, optics, psfs, units[k], int(k), d);
        record_item(d);
        ++rep.built;
      }
      const json m = load_json_file((d / "meta.json").string());
      manifest_items.push_back({{"id", units[k].id}, {"split", units[k].split}, {"source", units[k].source},
                                {"patches", m["patches"]}, {"source_index", k}});
      splits[units[k].split].push_back(units[k].id);
      bar.tick();
    }
    bar.finish();
    merge_patches(s, units, out);
  } else {
    std::vector<Item> items = s.kind == "uniform"  ? plan_uniform(s, optics, psfs)
                              : s.kind == "images" ? plan_images(s, optics, psfs)
                              : s.kind == "planes" ? plan_planes(s, optics, psfs)
                                                   : plan_hard(s, optics, psfs);
    rep.items = int(items.size());
    Progress bar("dataset " + s.name, items.size());
    for (std::size_t k = 0; k < items.size(); ++k) {
      const fs::path d = out / "items" / items[k].id;
      if (item_intact(d, items[k].id)) {
        ++rep.skipped;
      } else {
        fs::remove_all(d);
        items[k].build(d, derive_seed(s.seed, k));
        record_item(d);
        ++rep.built;
      }
      manifest_items.push_back({{"id", items[k].id}, {"split", items[k].split}, {"source", items[k].source}});
      splits[items[k].split].push_back(items[k].id);
      bar.tick();
    }
    bar.finish();
  }

  std::size_t bytes = 0;
  json files = file_list(out, {"items", "patches"}, bytes);
  json manifest = {{"schema", "phasebench.dataset/1"},
                   {"kind", s.kind},
                   {"name", s.name},
                   {"spec", s.resolved},
                   {"camera", s.camera.to_json()},
                   {"splits", splits},
                   {"split_rule", "per source folder, sorted file order: the first round(train_fraction * n) train, the rest test"},
                   {"items", manifest_items},
                   {"files", files}};
  write_text_atomic(out / "manifest.json", manifest.dump(1) + "\n");
  if (s.kind == "patches") fs::remove_all(out / "work");
  rep.files = files.size();
  rep.bytes = bytes;
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return rep;
}

DatasetRef DatasetRef::read(JsonFields& f) {
  DatasetRef r;
  r.dir = f.string("dir");
  if (f.has("spec")) r.spec = f.string("spec");
  else f.raw("spec");
  return r;
}

json ensure_dataset(const DatasetRef& ref) {
  const fs::path mf = ref.dir / "manifest.json";
  if (!fs::exists(mf)) {
    if (ref.spec.empty())
      throw UsageError("dataset " + ref.dir.string() + ": not built (no manifest.json) and no spec says how to build it");
    spdlog::info("building dataset {} from {}", ref.dir.string(), ref.spec.string());
    build_dataset(load_dataset_spec(ref.spec), ref.dir, true);  // another bench may be building it: wait
  }
  json m = load_json_file(mf.string());
  if (!ref.spec.empty() && m.contains("spec")) {
    const json want = load_dataset_spec(ref.spec).resolved;
    if (m["spec"] != want)
      throw UsageError("dataset " + ref.dir.string() + " was built from another spec than " + ref.spec.string() +
                       " (its manifest.json records the one it was built from); delete the folder to rebuild it");
  }
  return m;
}

VerifyReport verify_dataset(const fs::path& dir) {
  VerifyReport r;
  if (!fs::is_directory(dir)) throw UsageError("dataset verify: " + dir.string() + " is not a folder");
  if (!fs::exists(dir / "manifest.json")) {
    r.problems.push_back("no manifest.json: the build is incomplete (run dataset build with the same --spec and --out to resume it)");
    return r;
  }
  const json m = load_json_file((dir / "manifest.json").string());
  if (m.value("schema", "") != "phasebench.dataset/1") r.problems.push_back("manifest.json: unknown schema");
  std::set<std::string> listed;
  Progress bar("verify " + dir.filename().string(), m["files"].size());
  for (const auto& f : m["files"]) {
    const std::string rel = f["path"];
    listed.insert(rel);
    const fs::path p = dir / rel;
    ++r.files_checked;
    bar.tick();
    if (!fs::exists(p)) {
      r.problems.push_back(rel + ": missing");
      continue;
    }
    if (fs::file_size(p) != f["bytes"].get<std::uintmax_t>()) {
      r.problems.push_back(rel + ": size " + std::to_string(fs::file_size(p)) + " != " + std::to_string(f["bytes"].get<std::uintmax_t>()));
      continue;
    }
    if (sha256_file(p) != f["sha256"].get<std::string>()) r.problems.push_back(rel + ": SHA-256 differs (modified or corrupt)");
  }
  bar.finish();
  // Anything else in the folder is stray (a leftover temporary, a file copied in by hand).
  listed.insert("manifest.json");
  listed.insert("spec.json");
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (!e.is_directory() && !listed.count(fs::relative(e.path(), dir).generic_string()))
      r.problems.push_back(fs::relative(e.path(), dir).generic_string() + ": not in the manifest");
  return r;
}

}  // namespace phasebench::simulate
