// Dataset builder: formats (npy, Sintel .dpt), spec validation, determinism, resume, verify.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "phasebench/core/atomic_file.h"
#include "phasebench/core/error.h"
#include "phasebench/core/image_io.h"
#include "phasebench/core/json_fields.h"
#include "phasebench/core/npy.h"
#include "phasebench/core/parallel.h"
#include "phasebench/core/progress.h"
#include "phasebench/core/rng.h"
#include "phasebench/simulate/dataset.h"
#include "phasebench/simulate/sensor.h"

using namespace phasebench;
using namespace phasebench::simulate;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {
fs::path fresh_dir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("pb_ds_" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}
// thesis-kowa with small kernels so builds take milliseconds.
json small_camera() {
  json c = load_camera("thesis-kowa").to_json();
  c["psf"]["max_kernel_px"] = 15;
  return c;
}
// Two small textured PNG sources.
fs::path make_sources() {
  fs::path d = fresh_dir("src");
  Progress::set_enabled(false);
  for (int k = 0; k < 2; ++k) {
    Image img(64, 48, 3);
    Rng rng(std::uint64_t(k) + 10);
    for (auto& v : img.data) v = float(rng.uniform());
    write_image(d / ("img" + std::to_string(k) + ".png"), img);
  }
  return d;
}
std::string slurp(const fs::path& p) { return read_text_file(p); }
// Mean of raw 16x16 patch i (8-bit), and the mean of clean patch c (3x16x16 float) sampled as an
// RGGB mosaic: what the raw patch's mean should be without noise.
double raw_patch_mean(const std::uint8_t* r8, std::size_t i) {
  double s = 0;
  for (int k = 0; k < 256; ++k) s += r8[i * 256 + std::size_t(k)] / 255.0;
  return s / 256;
}
double clean_patch_mean_mosaic(const float* cl, int c) {
  double s = 0;
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x) s += cl[((std::size_t(c) * 3 + cfa_colour(Cfa::RGGB, x, y)) * 16 + y) * 16 + x];
  return s / 256;
}
}  // namespace

TEST(Npy, RoundTripAndTruncationRejected) {
  const fs::path d = fresh_dir("npy");
  std::vector<std::uint16_t> v = {1, 2, 65535, 7, 0, 9};
  write_npy(d / "a.npy", make_npy(NpyType::U16, {2, 3}, v));
  const NpyArray a = read_npy(d / "a.npy");
  EXPECT_EQ(a.shape, (std::vector<std::int64_t>{2, 3}));
  EXPECT_EQ(a.type, NpyType::U16);
  EXPECT_EQ(a.as<std::uint16_t>()[2], 65535);
  // numpy's header: magic, version 1.0, the dict, padded so the data starts on a 64-byte boundary.
  const std::string s = slurp(d / "a.npy");
  EXPECT_EQ(s.substr(0, 8), std::string("\x93NUMPY\x01\x00", 8));
  EXPECT_NE(s.find("{'descr': '<u2', 'fortran_order': False, 'shape': (2, 3), }"), std::string::npos);
  EXPECT_EQ((s.size() - 12) % 64, 0u);
  write_npy(d / "b.npy", make_npy(NpyType::F32, {3}, std::vector<float>{1, 2, 3}));
  EXPECT_NE(slurp(d / "b.npy").find("'shape': (3,)"), std::string::npos);
  write_text_atomic(d / "t.npy", s.substr(0, s.size() - 1));
  EXPECT_THROW(read_npy(d / "t.npy"), UsageError);
}

TEST(Sintel, DptRoundTripAndPairsFound) {
  const fs::path d = fresh_dir("sintel");
  Image z(5, 3, 1);
  for (int i = 0; i < 15; ++i) z.data[i] = 0.5f + float(i);
  fs::create_directories(d / "depth" / "alley_1");
  fs::create_directories(d / "final" / "alley_1");
  write_sintel_depth(d / "depth" / "alley_1" / "frame_0001.dpt", z);
  write_image(d / "final" / "alley_1" / "frame_0001.png", Image(5, 3, 3, 0.5f));
  const Image back = read_sintel_depth(d / "depth" / "alley_1" / "frame_0001.dpt");
  EXPECT_EQ(back.data, z.data);
  const auto pairs = find_rgbd_pairs(d);
  ASSERT_EQ(pairs.size(), 1u);
  EXPECT_EQ(pairs[0].id, "alley_1-frame_0001");
  write_text_atomic(d / "bad.dpt", std::string(20, 'x'));
  EXPECT_THROW(read_sintel_depth(d / "bad.dpt"), UsageError);
}

TEST(DatasetSpec, ErrorsNameTheField) {
  auto msg = [](const json& j) {
    try {
      parse_dataset_spec(j);
    } catch (const UsageError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(msg({{"kind", "uniform"}, {"sources", {"shared:kodak"}}, {"psi_value", 8}}).find("psi_value"), std::string::npos);
  EXPECT_NE(msg({{"kind", "uniform"}}).find("sources"), std::string::npos);
  EXPECT_NE(msg({{"kind", "nonsense"}}).find("kind"), std::string::npos);
  EXPECT_NE(msg({{"kind", "patches"}, {"sources", {"shared:kodak"}}, {"rotations", 3}}).find("rotations"), std::string::npos);
  EXPECT_NE(msg({{"kind", "uniform"}, {"sources", {"/no/such/folder"}}}).find("sources[0]"), std::string::npos);
  EXPECT_NE(msg({{"kind", "uniform"}, {"sources", {"shared:kodak"}}, {"seed", 1.5}}).find("seed: 1.5 is not a whole number"), std::string::npos);
  EXPECT_NE(msg({{"kind", "uniform"}, {"sources", {"shared:kodak"}}, {"seed", -1}}).find("seed: -1 is negative"), std::string::npos);
  // The low-rank PSF basis: linear model only, continuous Psi only with it, tolerance in range.
  EXPECT_NE(msg({{"kind", "uniform"}, {"sources", {"shared:kodak"}}, {"psf_basis_tolerance", 1e-4}}).find("psf_basis_tolerance"), std::string::npos);
  EXPECT_NE(msg({{"kind", "uniform"}, {"sources", {"shared:kodak"}}, {"model", "linear"}, {"continuous_psi", true}}).find("continuous_psi"),
            std::string::npos);
  EXPECT_NE(msg({{"kind", "uniform"}, {"sources", {"shared:kodak"}}, {"model", "linear"}, {"psf_basis_tolerance", 2}}).find("psf_basis_tolerance"),
            std::string::npos);
  EXPECT_EQ(msg({{"kind", "uniform"}, {"sources", {"shared:kodak"}}, {"model", "linear"}, {"psf_basis_tolerance", 1e-4}, {"continuous_psi", true}}),
            "no error");
  // The grouped occlusion model: occlusion model only, a group of 1 ... 1000 bins.
  EXPECT_NE(msg({{"kind", "uniform"}, {"sources", {"shared:kodak"}}, {"model", "linear"}, {"occlusion_group_bins", 10}}).find("occlusion_group_bins"),
            std::string::npos);
  EXPECT_NE(msg({{"kind", "uniform"}, {"sources", {"shared:kodak"}}, {"occlusion_group_bins", 0}}).find("occlusion_group_bins"), std::string::npos);
  EXPECT_EQ(msg({{"kind", "uniform"}, {"sources", {"shared:kodak"}}, {"occlusion_group_bins", 10}}), "no error");
  // An empty source folder is an error naming it, not a set of 0 items.
  const fs::path empty = fresh_dir("empty-source");
  const DatasetSpec s = parse_dataset_spec({{"kind", "uniform"}, {"sources", {empty.string()}}, {"psi", {0}}});
  try {
    build_dataset(s, fresh_dir("empty-out"));
    ADD_FAILURE() << "built a set from an empty folder";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("sources[0]"), std::string::npos) << e.what();
  }
}

TEST(Dataset, UniformBuildIsDeterministicResumableAndVerified) {
  const fs::path src = make_sources();
  const json j = {{"kind", "uniform"}, {"camera", small_camera()}, {"sources", {src.string()}}, {"psi", {8, -4}},
                  {"train_fraction", 0.5}, {"seed", 3}};
  const DatasetSpec s = parse_dataset_spec(j);
  const fs::path a = fresh_dir("uni-a"), b = fresh_dir("uni-b");
  set_thread_count(2);
  auto rep = build_dataset(s, a);
  EXPECT_EQ(rep.items, 4);
  EXPECT_EQ(rep.built, 4);
  EXPECT_TRUE(verify_dataset(a).problems.empty());
  const std::string manifest = slurp(a / "manifest.json");
  const json m = json::parse(manifest);
  EXPECT_EQ(m["splits"]["train"].size(), 2u);  // img0 at both Psi
  EXPECT_EQ(m["splits"]["test"].size(), 2u);
  for (const char* f : {"raw.png", "aif.exr", "coded_rgb.exr", "psi.exr", "labels.png", "depth.exr", "meta.json"})
    EXPECT_TRUE(fs::exists(a / "items" / "src-img0-psi+08.0" / f)) << f;

  // Same spec, one thread: the same bytes.
  set_thread_count(1);
  build_dataset(s, b);
  set_thread_count(0);
  EXPECT_EQ(slurp(b / "manifest.json"), manifest);

  // A second build skips everything.
  EXPECT_EQ(build_dataset(s, a).skipped, 4);

  // Resume after a "kill": an item without meta.json and no manifest is rebuilt, to the same bytes.
  fs::remove(a / "manifest.json");
  fs::remove(a / "items" / "src-img1-psi-04.0" / "meta.json");
  fs::remove(a / "items" / "src-img1-psi-04.0" / "raw.png");
  rep = build_dataset(s, a);
  EXPECT_EQ(rep.built, 1);
  EXPECT_EQ(rep.skipped, 3);
  EXPECT_EQ(slurp(a / "manifest.json"), manifest);

  // A torn file in a finished item (its meta.json intact) is caught by the item's own record and the
  // item rebuilt, even with the manifest gone; temporaries left by a kill are swept.
  fs::remove(a / "manifest.json");
  {
    const fs::path raw = a / "items" / "src-img1-psi-04.0" / "raw.png";
    const std::string bytes = slurp(raw);
    write_text_atomic(raw, bytes.substr(0, bytes.size() / 2));
  }
  write_text_atomic(a / "items" / "src-img0-psi+08.0" / ".aif.tmp999-1", "partial");
  rep = build_dataset(s, a);
  EXPECT_EQ(rep.built, 1);
  EXPECT_EQ(rep.skipped, 3);
  EXPECT_EQ(slurp(a / "manifest.json"), manifest);
  EXPECT_FALSE(fs::exists(a / "items" / "src-img0-psi+08.0" / ".aif.tmp999-1"));
  EXPECT_TRUE(verify_dataset(a).problems.empty());

  // Corruption and stray files are reported.
  {
    std::ofstream f(a / "items" / "src-img0-psi+08.0" / "psi.exr", std::ios::app);
    f << "x";
  }
  write_text_atomic(a / "items" / "stray.txt", "?");
  write_text_atomic(a / "notes.txt", "?");  // stray files are flagged anywhere, the top level too
  const auto v = verify_dataset(a);
  ASSERT_EQ(v.problems.size(), 3u);
  EXPECT_NE(v.problems[0].find("psi.exr"), std::string::npos);
  EXPECT_THROW(verify_dataset(a / "no-such-folder"), UsageError);

  // A different spec into the same folder is refused.
  json j2 = j;
  j2["seed"] = 4;
  EXPECT_THROW(build_dataset(parse_dataset_spec(j2), a), UsageError);
}

// A build that fails before its first item (here a source with a corrupt image) leaves a folder
// that the corrected spec may take over; once an item exists the folder keeps its spec.
TEST(Dataset, ACorrectedSpecReplacesABuildThatMadeNoItem) {
  Progress::set_enabled(false);
  const fs::path bad = fresh_dir("fix-bad-src");
  write_text_atomic(bad / "broken.png", "not a png");
  const fs::path out = fresh_dir("fix-out");
  json j = {{"kind", "uniform"}, {"camera", small_camera()}, {"sources", {bad.string()}}, {"psi", {0}}, {"noise", false}};
  EXPECT_THROW(build_dataset(parse_dataset_spec(j), out), std::exception);
  ASSERT_TRUE(fs::exists(out / "spec.json"));  // what the failed build left
  j["sources"] = {make_sources().string()};
  const DatasetSpec good = parse_dataset_spec(j);
  const BuildReport rep = build_dataset(good, out);
  EXPECT_GT(rep.built, 0);
  EXPECT_EQ(read_text_file(out / "spec.json"), good.resolved.dump(1) + "\n");
  EXPECT_TRUE(verify_dataset(out).problems.empty());
  // Built now: another spec is refused and the items stay.
  j["psi"] = {2};
  EXPECT_THROW(build_dataset(parse_dataset_spec(j), out), UsageError);
  EXPECT_TRUE(fs::exists(out / "manifest.json"));
}

TEST(Dataset, PatchesHaveTheirShapesLabelsAndMatchTheFullFrameImage) {
  const fs::path src = make_sources();
  const json j = {{"kind", "patches"}, {"camera", small_camera()}, {"sources", {src.string()}}, {"psi", {-4, 0, 10}},
                  {"patch_px", 16}, {"patches_per_image", 3}, {"rotations", 2}, {"train_fraction", 0.5},
                  {"noise", false}, {"seed", 2}};
  const DatasetSpec s = parse_dataset_spec(j);
  const fs::path out = fresh_dir("patches");
  build_dataset(s, out);
  EXPECT_TRUE(verify_dataset(out).problems.empty());
  const NpyArray raw = read_npy(out / "patches" / "train_raw.npy"), labels = read_npy(out / "patches" / "train_labels.npy");
  const NpyArray clean = read_npy(out / "patches" / "train_clean.npy"), ci = read_npy(out / "patches" / "train_clean_index.npy");
  ASSERT_EQ(raw.shape, (std::vector<std::int64_t>{3 * 2 * 3, 16, 16}));  // patches x rotations x classes
  EXPECT_EQ(clean.shape, (std::vector<std::int64_t>{3 * 2, 3, 16, 16}));
  std::vector<int> per_class(3, 0);
  for (std::size_t i = 0; i < labels.count(); ++i) ++per_class[labels.as<std::uint8_t>()[i]];
  EXPECT_EQ(per_class, (std::vector<int>{6, 6, 6}));
  for (std::size_t i = 0; i < ci.count(); ++i) EXPECT_LT(ci.as<std::int32_t>()[i], 6);
  // Without noise and at Psi = -4 (class 0), a raw patch's mean is its clean patch's mean mosaic
  // (blur preserves brightness; quantisation adds at most 1/510).
  const auto* r8 = raw.as<std::uint8_t>();
  const auto* cl = clean.as<float>();
  auto raw_mean = [&](std::size_t i) { return raw_patch_mean(r8, i); };
  auto clean_mean = [&](int c) { return clean_patch_mean_mosaic(cl, c); };
  for (std::size_t i = 0; i < labels.count(); ++i)
    if (labels.as<std::uint8_t>()[i] == 0) EXPECT_NEAR(raw_mean(i), clean_mean(ci.as<std::int32_t>()[i]), 0.05);
}

// The pairing of raw and clean patches, on sources whose brightness ramps across the frame so that
// patches at different places have clearly different means: each raw patch matches its own clean
// patch's mean mosaic to 0.006 and every other clean patch's is at least 0.02 away (on white-noise
// sources every patch mean is ~0.5 and a wrong pairing passed the test above).
TEST(Dataset, PatchesArePairedWithTheirOwnCleanPatch) {
  const fs::path d = fresh_dir("ramps");
  for (int k = 0; k < 2; ++k) {
    Image img(96, 64, 3);
    for (int c = 0; c < 3; ++c)
      for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 96; ++x) img.at(x, y, c) = float(0.05 + 0.8 * (x + 96.0 * y / 64 + 40 * k) / 230.0 + 0.02 * c);
    write_image(d / ("ramp" + std::to_string(k) + ".exr"), img);
  }
  const json j = {{"kind", "patches"}, {"camera", small_camera()}, {"sources", {d.string()}}, {"psi", {-4, 6}}, {"patch_px", 16},
                  {"patches_per_image", 6}, {"rotations", 2}, {"train_fraction", 1.0}, {"noise", false}, {"min_patch_std", 0.0},
                  {"seed", 4}};
  const fs::path out = fresh_dir("ramps-out");
  build_dataset(parse_dataset_spec(j), out);
  const NpyArray raw = read_npy(out / "patches" / "train_raw.npy"), labels = read_npy(out / "patches" / "train_labels.npy");
  const NpyArray clean = read_npy(out / "patches" / "train_clean.npy"), ci = read_npy(out / "patches" / "train_clean_index.npy");
  const auto* r8 = raw.as<std::uint8_t>();
  const auto* cl = clean.as<float>();
  auto raw_mean = [&](std::size_t i) { return raw_patch_mean(r8, i); };
  auto clean_mean = [&](int c) { return clean_patch_mean_mosaic(cl, c); };
  // The ramp's direction inside a patch tells its quarter turn: right half minus left half, bottom
  // minus top.
  auto raw_slope = [&](std::size_t i, bool vertical) {
    double s = 0;
    for (int y = 0; y < 16; ++y)
      for (int x = 0; x < 16; ++x) s += ((vertical ? y : x) >= 8 ? 1 : -1) * r8[i * 256 + std::size_t(y) * 16 + x] / 255.0;
    return s / 128;
  };
  auto clean_slope = [&](int c, bool vertical) {
    double s = 0;
    for (int y = 0; y < 16; ++y)
      for (int x = 0; x < 16; ++x) s += ((vertical ? y : x) >= 8 ? 1 : -1) * cl[((std::size_t(c) * 3 + cfa_colour(Cfa::RGGB, x, y)) * 16 + y) * 16 + x];
    return s / 128;
  };
  const int n_clean = int(clean.shape[0]);
  int checked = 0;
  for (std::size_t i = 0; i < labels.count(); ++i) {
    const int own = ci.as<std::int32_t>()[i];
    const double m = raw_mean(i);
    EXPECT_NEAR(m, clean_mean(own), 0.006) << "patch " << i << " class " << int(labels.as<std::uint8_t>()[i]);
    EXPECT_NEAR(raw_slope(i, false), clean_slope(own, false), 0.008) << "patch " << i;
    EXPECT_NEAR(raw_slope(i, true), clean_slope(own, true), 0.008) << "patch " << i;
    for (int c = 0; c < n_clean; ++c)
      if (c != own && std::fabs(clean_mean(c) - clean_mean(own)) > 0.03) EXPECT_GT(std::fabs(m - clean_mean(c)), 0.02) << "patch " << i;
    ++checked;
  }
  EXPECT_EQ(checked, 2 * 6 * 2 * 2);
}

TEST(Dataset, ImagesFromRenderFoldersWithRotationsAndSky) {
  const fs::path root = fresh_dir("rgbd");
  for (int k = 0; k < 2; ++k) {
    const fs::path d = root / ("scene_" + std::to_string(k));
    fs::create_directories(d);
    Image rgb(40, 24, 3, 0.3f + 0.2f * float(k));
    Image z(40, 24, std::vector<std::string>{"Z"});
    for (int y = 0; y < 24; ++y)
      for (int x = 0; x < 40; ++x) z.at(x, y) = y < 6 ? 1e10f : 0.6f + 0.05f * float(x);
    write_image(d / "rgb.exr", rgb);
    write_image(d / "depth.exr", z);
  }
  const json j = {{"kind", "images"}, {"camera", small_camera()}, {"sources", {root.string()}}, {"quarter_turns", {0, 1}}};
  const fs::path out = fresh_dir("images");
  const auto rep = build_dataset(parse_dataset_spec(j), out);
  EXPECT_EQ(rep.items, 4);
  const Image turned = read_image(out / "items" / "scene_0-rot90" / "psi.exr");
  EXPECT_EQ(turned.width, 24);
  EXPECT_EQ(turned.height, 40);
  const json meta = load_json_file((out / "items" / "scene_0-rot0" / "meta.json").string());
  EXPECT_EQ(meta["psi"]["background_pixels"].get<int>(), 40 * 6);
  const json m = load_json_file((out / "manifest.json").string());
  EXPECT_EQ(m["splits"]["train"].size(), 2u);  // scene_0 (both turns) of two scenes at 0.7 -> round(1.4) = 1
}

TEST(Dataset, HardCasesAllBuild) {
  const json j = {{"kind", "hard"}, {"camera", small_camera()}};
  const fs::path out = fresh_dir("hard");
  const auto rep = build_dataset(parse_dataset_spec(j), out);
  EXPECT_GE(rep.items, 15);
  EXPECT_TRUE(verify_dataset(out).problems.empty());
  const json sat = load_json_file((out / "items" / "hard-saturated" / "meta.json").string());
  EXPECT_EQ(sat["psi"]["occupied_bins"].get<int>(), 1);
  const json miss = load_json_file((out / "items" / "hard-missing-depth" / "meta.json").string());
  EXPECT_GT(miss["psi"]["invalid_pixels"].get<int>(), 0);
  EXPECT_TRUE(fs::exists(out / "items" / "hard-missing-depth" / "valid.png"));
  const json beyond = load_json_file((out / "items" / "hard-beyond-near" / "meta.json").string());
  EXPECT_EQ(beyond["psi"]["clamped_near_pixels"].get<int>(), 96 * 64);
  const Image tiny = read_image(out / "items" / "hard-tiny-1x1" / "raw.png");
  EXPECT_EQ(tiny.width, 1);
}

// Kodak is for evaluation only: a training loader refuses a set built from it, or from one Kodak file.
TEST(Dataset, TrainingLoadersRefuseKodakSources) {
  const auto manifest = [](const std::string& src) { return json{{"spec", {{"sources", {"shared:natural", src}}}}}; };
  EXPECT_THROW(refuse_evaluation_only_sources(manifest("shared:kodak"), "set"), UsageError);
  EXPECT_THROW(refuse_evaluation_only_sources(manifest("shared:kodak/kodim05.png"), "set"), UsageError);
  EXPECT_THROW(refuse_evaluation_only_sources(manifest((shared_data_dir() / "kodak" / ".." / "kodak").string()), "set"), UsageError);
  EXPECT_NO_THROW(refuse_evaluation_only_sources(manifest("shared:natural/astronaut.png"), "set"));
  EXPECT_FALSE(is_evaluation_only(shared_data_dir() / "kodak-like-name"));
  EXPECT_TRUE(is_evaluation_only(shared_data_dir() / "kodak"));
}

// Patches drawn from a render set's items/ folder take the scenes in the order the images kind
// splits by, so the same train_fraction keeps the held-out scenes out of both; a different fraction
// (the classifier trained on a scene the FCN is validated on) is refused before anything is built.
TEST(Dataset, PatchesFromRenderScenesSplitLikeTheImagesSetAndOverlapIsRefused) {
  const fs::path root = fresh_dir("render_items");
  for (int k = 0; k < 4; ++k) {
    const fs::path d = root / ("scene-" + std::to_string(k));
    fs::create_directories(d);
    Image rgb(64, 48, 3);
    Rng rng(std::uint64_t(k) + 40);
    for (auto& v : rgb.data) v = float(rng.uniform());
    write_image(d / "rgb.exr", rgb);
    write_image(d / "depth.exr", Image(64, 48, std::vector<std::string>{"Z"}, 0.9f));
  }
  const auto images = parse_dataset_spec({{"kind", "images"}, {"name", "frames"}, {"camera", small_camera()},
                                          {"sources", {root.string()}}, {"train_fraction", 0.75}});
  const auto patches_spec = [&](double f) {
    return parse_dataset_spec({{"kind", "patches"}, {"name", "patches"}, {"camera", small_camera()}, {"sources", {root.string()}},
                               {"patch_px", 16}, {"patches_per_image", 2}, {"psi", {0, 5}}, {"train_fraction", f}});
  };
  const auto plan = planned_source_splits(patches_spec(0.75));
  ASSERT_EQ(plan.size(), 4u);
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(plan[k].source, root.string() + "/scene-" + std::to_string(k) + "/rgb.exr");
    EXPECT_EQ(plan[k].split, k < 3 ? "train" : "test");
  }
  const auto frames = planned_source_splits(images);
  ASSERT_EQ(frames.size(), 4u);
  EXPECT_EQ(frames[3].source, root.string() + "/scene-3");
  EXPECT_EQ(frames[3].split, "test");
  EXPECT_NO_THROW(refuse_train_test_overlap(patches_spec(0.75), images, "FCN"));
  EXPECT_NO_THROW(refuse_train_test_overlap(patches_spec(0.5), images, "FCN"));
  // The same folder written another way is the same scenes.
  const auto other_name = parse_dataset_spec({{"kind", "patches"}, {"name", "patches"}, {"camera", small_camera()},
                                              {"sources", {(root / "." / "").string()}}, {"patch_px", 16}, {"patches_per_image", 2},
                                              {"psi", {0, 5}}, {"train_fraction", 1.0}});
  EXPECT_THROW(refuse_train_test_overlap(other_name, images, "FCN"), UsageError);
  try {
    refuse_train_test_overlap(patches_spec(1.0), images, "FCN");
    ADD_FAILURE() << "a patch from the held-out scene was accepted";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("scene-3/rgb.exr"), std::string::npos) << e.what();
  }
  // The built patches set names the scenes as the plan does.
  const fs::path out = fresh_dir("render_patches");
  build_dataset(patches_spec(0.75), out);
  const json m = load_json_file((out / "manifest.json").string());
  ASSERT_EQ(m["items"].size(), 4u);
  EXPECT_EQ(m["items"][3]["source"].get<std::string>(), root.string() + "/scene-3/rgb.exr");
  EXPECT_EQ(m["items"][3]["split"].get<std::string>(), "test");
}

// A camera given as a file (a learned FCN mask) is part of the set's identity by content: the same
// path with another mask is another spec, so ensure_dataset never reuses a set imaged with the old one.
TEST(DatasetSpec, CameraFileContentIsPartOfTheIdentity) {
  const fs::path d = fresh_dir("camera_file");
  const fs::path cam = d / "camera.json";
  json c = small_camera();
  write_text_atomic(cam, c.dump());
  const json j = {{"kind", "uniform"}, {"camera", cam.string()}, {"sources", {make_sources().string()}}};
  const json a = parse_dataset_spec(j).resolved;
  c["mask"]["phases_rad"][0] = c["mask"]["phases_rad"][0].get<double>() + 0.5;
  write_text_atomic(cam, c.dump());
  const json b = parse_dataset_spec(j).resolved;
  EXPECT_NE(a, b);
  EXPECT_EQ(a["camera"], b["camera"]);  // the name as written stays
  // A preset keeps the identity it always had (no content recorded).
  EXPECT_FALSE(parse_dataset_spec({{"kind", "uniform"}, {"camera", "thesis-kowa"}, {"sources", {make_sources().string()}}})
                   .resolved.contains("camera_config"));
}

// "photo_encoding": "values" takes a PNG's values as the intensities (no sRGB decoding), records it
// in meta.json, takes an EXR as its 8-bit sRGB export, refuses an unknown encoding by the field's
// name; the default decodes.
TEST(Dataset, PhotoEncodingValuesTakesTheStoredValuesAsIntensities) {
  const fs::path src = fresh_dir("enc-src");
  Progress::set_enabled(false);
  Image img(32, 24, 3, 0.5f);
  for (int x = 0; x < 32; ++x) img.at(x, 3, 1) = 0.8f;
  write_image(src / "grey.png", img, WriteOptions{PixelType::UInt16});
  json j = {{"kind", "uniform"}, {"camera", small_camera()}, {"sources", {src.string()}}, {"psi", {0}}, {"noise", false}};
  const fs::path lin = fresh_dir("enc-srgb"), val = fresh_dir("enc-values");
  build_dataset(parse_dataset_spec(j), lin);
  j["photo_encoding"] = "values";
  const DatasetSpec sv = parse_dataset_spec(j);
  EXPECT_EQ(sv.resolved.value("photo_encoding", ""), "values");
  build_dataset(sv, val);
  const Image a_lin = read_image(lin / "items" / "enc-src-grey-psi+00.0" / "aif.exr");
  const Image a_val = read_image(val / "items" / "enc-src-grey-psi+00.0" / "aif.exr");
  EXPECT_NEAR(a_val.at(10, 12, 0), 0.5f, 1e-4);            // the stored value itself
  EXPECT_NEAR(a_val.at(10, 3, 1), 0.8f, 1e-4);
  EXPECT_NEAR(a_lin.at(10, 12, 0), srgb_to_linear(0.5f), 1e-4);  // decoded: 0.214
  EXPECT_EQ(load_json_file((val / "items" / "enc-src-grey-psi+00.0" / "meta.json").string()).value("photo_encoding", ""), "values");
  EXPECT_FALSE(load_json_file((lin / "items" / "enc-src-grey-psi+00.0" / "meta.json").string()).contains("photo_encoding"));
  // An EXR holds light, not values: it enters as the values of its 8-bit sRGB export (a render saved
  // as PNG), recorded in meta.json, never as its light read as values. Truth from the sRGB formula.
  const fs::path exr = fresh_dir("enc-exr");
  Image light = img;
  light.at(5, 5, 2) = 2.0f;  // above white: the export clips it
  write_image(exr / "light.exr", light);
  json je = j;
  je["sources"] = {exr.string()};
  const fs::path eo = fresh_dir("enc-exr-out");
  build_dataset(parse_dataset_spec(je), eo);
  const Image a_exr = read_image(eo / "items" / "enc-exr-light-psi+00.0" / "aif.exr");
  const auto srgb8 = [](double l) { return std::round(255.0 * (1.055 * std::pow(l, 1.0 / 2.4) - 0.055)) / 255.0; };
  EXPECT_NEAR(a_exr.at(10, 12, 0), srgb8(0.5), 1e-5);  // 188/255, not 0.5
  EXPECT_NEAR(a_exr.at(10, 3, 1), srgb8(0.8), 1e-5);
  EXPECT_NEAR(a_exr.at(5, 5, 2), 1.0, 1e-6);
  EXPECT_EQ(load_json_file((eo / "items" / "enc-exr-light-psi+00.0" / "meta.json").string()).value("source_encoding", ""),
            "linear EXR as its 8-bit sRGB values");
  j["photo_encoding"] = "gamma";
  try {
    parse_dataset_spec(j);
    ADD_FAILURE() << "accepted photo_encoding gamma";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("photo_encoding"), std::string::npos) << e.what();
  }
}
