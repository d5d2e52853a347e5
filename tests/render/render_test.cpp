// The Blender driver against analytic truths (needs Debian's blender; skipped without it).
#include "phasebench/render/render.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <thread>
#include <tuple>
#include <vector>

#include "phasebench/core/error.h"
#include "phasebench/core/folder_lock.h"
#include "phasebench/core/image_io.h"
#include "phasebench/render/postprocess.h"
#include "phasebench/simulate/dataset.h"

namespace phasebench::render {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

bool have_blender() { return std::system("command -v blender > /dev/null 2>&1") == 0; }

json base(const std::string& family, int w, int h) {
  return {{"family", family}, {"seed", 1}, {"width", w}, {"height", h}, {"samples", 4},
          {"camera", {{"focal_length_mm", 16.0}, {"sensor_width_mm", 1.28}}}};
}

fs::path tmp(const std::string& n) {
  const fs::path p = fs::temp_directory_path() / ("phasebench_render_" + n);
  fs::remove_all(p);
  return p;
}

// An executable shell script in dir standing in for Blender; returns its path.
fs::path stand_in_blender(const fs::path& dir, const std::string& name, const std::string& body) {
  const fs::path f = dir / name;
  std::ofstream(f) << "#!/bin/sh\n" << body;
  fs::permissions(f, fs::perms::owner_all);
  return f;
}

// A stand-in that appends the arguments it was called with (the scene's paths) to `calls` and fails.
fs::path recording_blender(const fs::path& dir, const fs::path& calls) {
  return stand_in_blender(dir, "blender-record.sh", "echo \"$@\" >> '" + calls.string() + "'\nexit 3\n");
}

// The quick preset at 96x48 and 2 samples: a furnished scene in a few seconds.
RenderPreset tiny_quick_preset() {
  RenderPreset p = render_preset("quick");
  p.width = 96;
  p.height = 48;
  p.samples = 2;
  return p;
}

TEST(Render, FrontoParallelPlaneHasItsDistanceInEveryPixel) {
  if (!have_blender()) GTEST_SKIP() << "blender not installed";
  json s = base("plane", 48, 24);
  s["distance_m"] = 1.37;
  const fs::path d = tmp("plane");
  const json meta = render_scene(s, d, {});
  const Image z = read_image(d / "depth.exr", ReadOptions{{"Z"}});
  for (float v : z.data) ASSERT_NEAR(v, 1.37, 1e-5);
  EXPECT_EQ(meta["depth"]["background_pixels"], 0);
  EXPECT_TRUE(fs::exists(d / "preview.png"));
  fs::remove_all(d);
}

TEST(Render, SphereMatchesItsAnalyticPlanarDepth) {
  if (!have_blender()) GTEST_SKIP() << "blender not installed";
  const int w = 64, h = 32;
  const double r = 0.02, cy = 1.0, f = 16.0, sw = 1.28;
  json s = base("sphere", w, h);
  s["radius_m"] = r;
  s["centre_m"] = {0.0, cy, 0.0};
  const fs::path d = tmp("sphere");
  render_scene(s, d, {});
  const Image z = read_image(d / "depth.exr", ReadOptions{{"Z"}});
  int hits = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      // Ray through the pixel centre: camera at the origin looking along +Y, image x to +X, image y down (-Z).
      const double px = ((x + 0.5) / w - 0.5) * sw, pz = -((y + 0.5) / h - 0.5) * sw * h / w;
      double dx = px / f, dy = 1.0, dz = pz / f;  // direction with unit y component: t is planar depth
      const double a = dx * dx + dy * dy + dz * dz, b = -2 * cy * dy, c = cy * cy - r * r;
      const double disc = b * b - 4 * a * c;
      const float got = z.at(x, y);
      if (disc < 0) {
        EXPECT_GE(got, 1e9f) << x << "," << y;  // background
        continue;
      }
      const double t = (-b - std::sqrt(disc)) / (2 * a);
      if (disc < 1e-6 * b * b) continue;  // grazing rays at the silhouette: tessellation decides
      EXPECT_NEAR(got, t, 2e-4) << x << "," << y;
      ++hits;
    }
  EXPECT_GT(hits, 200);
  fs::remove_all(d);
}

// Point sampling (the presets' filter width 0.01 px): every pixel holds one surface, so the
// background around a sphere is the world's colour exactly, as in a pixel far from it; Blender's
// default 1.5 px filter blends the sphere into the pixels beside its silhouette.
TEST(Render, PointSampledPixelsHoldOneSurface) {
  if (!have_blender()) GTEST_SKIP() << "blender not installed";
  const int w = 48, h = 24;
  int blended_at_default = 0;
  for (double width : {0.01, 1.5}) {
    json s = base("sphere", w, h);
    s["radius_m"] = 0.02;
    s["centre_m"] = {0.0, 1.0, 0.0};
    s["denoise"] = false;
    s["exposure"] = "none";
    s["filter_width_px"] = width;
    const fs::path d = tmp("point_sampled");
    render_scene(s, d, {});
    const Image rgb = read_image(d / "rgb.exr", ReadOptions{{"R", "G", "B"}});
    const Image z = read_image(d / "depth.exr", ReadOptions{{"Z"}});
    ASSERT_GE(z.at(0, 0), 1e9f);
    int background = 0, blended = 0;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        if (z.at(x, y) < 1e9f) continue;
        ++background;
        bool same = true;
        for (int c = 0; c < 3; ++c) same = same && std::abs(rgb.at(x, y, c) - rgb.at(0, 0, c)) <= 1e-5f;
        blended += !same;
      }
    EXPECT_GT(background, w * h / 4);
    if (width < 0.1) {
      EXPECT_EQ(blended, 0) << "background pixels that hold some of the sphere";
    } else {
      blended_at_default = blended;
    }
    fs::remove_all(d);
  }
  EXPECT_GT(blended_at_default, 10);  // the test can fail: a wide filter does blend
}

// A point-sampled colour render's own depth pass (Cycles writes it from each pixel's first sample)
// is the separate 1-sample depth render's bytes, on a furnished scene with edges everywhere, so the
// presets take it from there and skip that render; its timing says so.
TEST(Render, DepthFromThePointSampledColourRenderIsTheSeparateOnes) {
  if (!have_blender()) GTEST_SKIP() << "blender not installed";
  const auto cam = simulate::load_camera("thesis-kowa");
  json s = preset_scene_spec(tiny_quick_preset(), cam, 0, 7, {});
  ASSERT_EQ(s["filter_width_px"], 0.01);
  const fs::path a = tmp("depth_colour"), b = tmp("depth_separate");
  const json ma = render_scene(s, a, {}, &cam);
  s["depth_pass"] = "separate";
  const json mb = render_scene(s, b, {}, &cam);
  EXPECT_EQ(ma["scene"]["depth_pass"], "colour");
  EXPECT_EQ(mb["scene"]["depth_pass"], "separate");
  const Image za = read_image(a / "depth.exr"), zb = read_image(b / "depth.exr");
  EXPECT_EQ(za.data, zb.data);
  int foreground = 0;
  for (float v : za.data) foreground += v < 1e9f;
  EXPECT_GT(foreground, int(za.data.size()) / 2);
  EXPECT_LT(ma["scene"]["seconds"]["render_depth"].get<double>(), 0.1) << ma["scene"]["seconds"].dump();  // no depth render ran
  for (const auto& d : {a, b}) fs::remove_all(d);
}

TEST(Render, EmissivePatchComesOutAtItsLinearRadiance) {
  if (!have_blender()) GTEST_SKIP() << "blender not installed";
  json s = base("emissive", 16, 8);
  s["radiance"] = {0.2, 0.45, 0.8};
  const fs::path d = tmp("emissive");
  render_scene(s, d, {});
  const Image rgb = read_image(d / "rgb.exr", ReadOptions{{"R", "G", "B"}});
  for (int c = 0; c < 3; ++c)
    for (std::size_t i = 0; i < rgb.plane_size(); ++i) ASSERT_NEAR(rgb.plane(c)[i], s["radiance"][c].get<double>(), 1e-5);
  fs::remove_all(d);
}

TEST(Render, SameSpecGivesTheSameDepthAndGeometry) {
  if (!have_blender()) GTEST_SKIP() << "blender not installed";
  const RenderPreset p = tiny_quick_preset();
  const auto cam = simulate::load_camera("thesis-kowa");
  const json s = preset_scene_spec(p, cam, 0, 5, {});
  const fs::path a = tmp("same_a"), b = tmp("same_b");
  const json ma = render_scene(s, a, {}, &cam);
  render_scene(s, b, {}, &cam);
  EXPECT_EQ(read_image(a / "depth.exr").data, read_image(b / "depth.exr").data);
  EXPECT_GT(ma["psi"]["occupied_bins"].get<int>(), 20) << ma["psi"].dump();
  const json other = preset_scene_spec(p, cam, 2, 5, {});  // another indoor scene: different geometry
  const fs::path c = tmp("same_c");
  render_scene(other, c, {});
  EXPECT_NE(read_image(a / "depth.exr").data, read_image(c / "depth.exr").data);
  for (const auto& d : {a, b, c}) fs::remove_all(d);
}

TEST(Render, KeptPassesDenoiseAgainToTheSameFrame) {
  if (!have_blender()) GTEST_SKIP() << "blender not installed";
  const RenderPreset p = tiny_quick_preset();
  const auto cam = simulate::load_camera("thesis-kowa");
  RenderOptions o;
  o.keep_passes = true;
  const json s = preset_scene_spec(p, cam, 1, 5, o);
  const fs::path d = tmp("kept"), again = tmp("kept_again"), other = tmp("kept_other");
  render_scene(s, d, o, &cam);
  ASSERT_TRUE(fs::exists(d / "passes" / "rgb_render.exr"));
  // The default settings give the rendered frame back, bit for bit; other settings another frame.
  redenoise_scene(d, again, DenoiseOptions{});
  EXPECT_EQ(read_image(d / "rgb.exr").data, read_image(again / "rgb.exr").data);
  DenoiseOptions wide;
  wide.sigma_space_px = 12;
  const json post = redenoise_scene(d, other, wide);
  EXPECT_NE(read_image(d / "rgb.exr").data, read_image(other / "rgb.exr").data);
  EXPECT_EQ(post["denoise_options"]["sigma_space_px"], 12.0);
  EXPECT_EQ(read_image(d / "depth.exr").data, read_image(other / "depth.exr").data);
  // Without kept passes it says what to do; the render itself is never the output.
  fs::remove_all(d / "passes");
  try {
    redenoise_scene(d, tmp("kept_none"), DenoiseOptions{});
    FAIL() << "no passes accepted";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("--keep-passes"), std::string::npos) << e.what();
  }
  for (const auto& f : {d, again, other}) fs::remove_all(f);
}

TEST(Render, MissingBlenderAndBadSpecsGiveClearErrors) {
  RenderOptions o;
  o.blender = "/nonexistent/blender";
  json s = base("plane", 8, 8);
  s["distance_m"] = 1.0;
  try {
    render_scene(s, tmp("noblender"), o);
    FAIL();
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("blender not found"), std::string::npos) << e.what();
  }
  json bad = base("volcano", 8, 8);
  try {
    render_scene(bad, tmp("bad"), {});
    FAIL();
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("spec.family"), std::string::npos) << e.what();
  }
  json big = base("indoor", 0, 8);
  EXPECT_THROW(render_scene(big, tmp("bad2"), {}), UsageError);
  EXPECT_THROW(render_preset("huge"), UsageError);
  // The denoiser's settings and the sampling switches are checked by name before Blender starts.
  for (const auto& [key, value, field] : {std::tuple{"denoise_filter", json{{"diameter_px", 0}}, "denoise_filter.diameter_px"},
                                          std::tuple{"denoise_filter", json{{"sigma_space_px", -1}}, "denoise_filter.sigma_space_px"},
                                          std::tuple{"denoise_filter", json{{"radius", 3}}, "denoise_filter.radius"},
                                          std::tuple{"denoise_filter", json(3), "denoise_filter"},
                                          std::tuple{"adaptive_threshold", json(2.0), "adaptive_threshold"},
                                          std::tuple{"light_passes", json("yes"), "light_passes"},
                                          std::tuple{"filter_width_px", json(0.0), "filter_width_px"},
                                          std::tuple{"filter_width_px", json("wide"), "filter_width_px"},
                                          std::tuple{"depth_pass", json("both"), "depth_pass"},
                                          std::tuple{"depth_pass", json("colour"), "depth_pass"}}) {  // the default 1.5 px filter
    json b = base("plane", 8, 8);
    b["distance_m"] = 1.0;
    b[key] = value;
    try {
      render_scene(b, tmp("bad_filter"), o);
      FAIL() << field;
    } catch (const UsageError& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  }
  // The presets record the filter, so a set rendered with other settings is not taken as finished.
  const json spec = preset_scene_spec(render_preset("quick"), simulate::load_camera("thesis-kowa"), 0, 1, {});
  EXPECT_EQ(spec["denoise_filter"]["diameter_px"], DenoiseOptions{}.diameter_px);
  EXPECT_EQ(denoise_options_of(spec).depth_weight, DenoiseOptions{}.depth_weight);
  EXPECT_EQ(spec["filter_width_px"], 0.01);  // point sampling unless asked otherwise
  RenderOptions wide;
  wide.filter_width_px = 1.5;
  EXPECT_EQ(preset_scene_spec(render_preset("quick"), simulate::load_camera("thesis-kowa"), 0, 1, wide)["filter_width_px"], 1.5);
  DenoiseOptions other;
  other.diameter_px = 5;
  other.sigma_space_px = 1.5;
  other.sigma_guide = 0.3;
  other.depth_weight = 7;
  const DenoiseOptions back = denoise_options_of(json{{"denoise_filter", denoise_filter_json(other)}});
  EXPECT_EQ(back.diameter_px, 5);
  EXPECT_EQ(back.sigma_space_px, 1.5);
  EXPECT_EQ(back.sigma_guide, 0.3);
  EXPECT_EQ(back.depth_weight, 7.0);
}

}  // namespace
}  // namespace phasebench::render

namespace phasebench::render {
namespace {

// The "dataset" render camera of the presets: 40 degrees wide.
json dataset_camera() { return {{"focal_length_mm", 16.0}, {"sensor_width_mm", 2 * 16.0 * std::tan(20.0 * M_PI / 180.0)}}; }

TEST(Render, TextureFeaturesSpanTheSamePixelsAtTwoDistances) {
  if (!have_blender()) GTEST_SKIP() << "blender not installed";
  // The scale rule (scenes/pb_materials.py): a material built for depth d has its finest albedo
  // features 4-10 px wide at d, whatever d is. Measured on the albedo pass of a rendered plane.
  for (const char* material : {"stone", "concrete", "wood"}) {
    std::vector<double> sizes;
    for (double d : {0.6, 2.0}) {
      json s = base("plane", 192, 96);
      s["camera"] = dataset_camera();
      s["distance_m"] = d;
      s["material"] = material;
      s["samples"] = 2;
      const fs::path dir = tmp(std::string("texture_") + material);
      render_scene(s, dir, {});
      const Image albedo = read_image(dir / "albedo.exr", ReadOptions{{"R", "G", "B"}});
      const double px = correlation_length_px(luma(albedo), 48);
      EXPECT_GE(px, 1.0) << material << " at " << d << " m";  // a 0.5 autocorrelation lag: about 1/4 of a feature
      EXPECT_LE(px, 15.0) << material << " at " << d << " m";
      sizes.push_back(px);
      fs::remove_all(dir);
    }
    // Without the rule the same material 3.3x farther would show features 3.3x smaller; with it
    // they stay within the 4-10 px draw (a factor 2.5) and the estimator's spread.
    EXPECT_LT(std::abs(std::log(sizes[0] / sizes[1])), std::log(3.0)) << material << ": " << sizes[0] << " px vs " << sizes[1] << " px";
  }
}

TEST(Render, DatasetAndPhysicalViewsDifferOnlyInTheRenderCamera) {
  const auto cam = simulate::load_camera("thesis-kowa");
  const RenderPreset p = render_preset("tauagent");
  RenderOptions physical;
  physical.physical_view = true;
  const json d = preset_scene_spec(p, cam, 3, 7, {}), ph = preset_scene_spec(p, cam, 3, 7, physical);
  EXPECT_EQ(d["view"], "dataset");
  EXPECT_EQ(ph["view"], "physical");
  // dataset: 40 degrees wide; physical: the coded camera's own sensor behind its own lens.
  EXPECT_NEAR(2 * std::atan(d["camera"]["sensor_width_mm"].get<double>() / (2 * d["camera"]["focal_length_mm"].get<double>())) * 180 / M_PI,
              40.0, 1e-9);
  EXPECT_NEAR(ph["camera"]["sensor_width_mm"].get<double>(), cam.sensor.pixel_pitch_um * 1e-3 * cam.sensor.width_px, 1e-12);
  EXPECT_EQ(ph["camera"]["focal_length_mm"].get<double>(), cam.focal_length_mm);
  json rest_d = d, rest_ph = ph;
  for (auto* j : {&rest_d, &rest_ph}) {
    j->erase("camera");
    j->erase("view");
  }
  EXPECT_EQ(rest_d, rest_ph);  // the same place, seed and working range
}

TEST(Render, DisplacedSurfaceKeepsDepthWithinItsAmplitude) {
  if (!have_blender()) GTEST_SKIP() << "blender not installed";
  json s = base("plane", 96, 48);
  s["camera"] = dataset_camera();
  s["distance_m"] = 1.0;
  s["displace_m"] = 0.02;  // offsets within +-1 cm along the view axis
  const fs::path d = tmp("displaced");
  render_scene(s, d, {});
  const Image z = read_image(d / "depth.exr", ReadOptions{{"Z"}});
  float lo = 1e9f, hi = 0;
  for (float v : z.data) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  EXPECT_GE(lo, 1.0f - 0.0101f);
  EXPECT_LE(hi, 1.0f + 0.0101f);
  EXPECT_GT(hi - lo, 0.002f) << "no relief rendered";
  fs::remove_all(d);
}

TEST(Render, EveryLayoutRendersHeadlessWithPropsRestingAndTexture) {
  if (!have_blender()) GTEST_SKIP() << "blender not installed";
  const auto cam = simulate::load_camera("thesis-kowa");
  RenderPreset p = render_preset("quick");
  p.width = 128;
  p.height = 64;
  p.samples = 2;
  for (const auto& [family, layouts] : {std::pair{std::string("indoor"), std::vector<std::string>{"pictures", "bookcase", "kitchen", "window"}},
                                        std::pair{std::string("outdoor"), std::vector<std::string>{"garden", "street", "woodland", "yard"}}})
    for (const auto& layout : layouts) {
      json s = preset_scene_spec(p, cam, family == "indoor" ? 0 : 1, 3, {});
      s["layout"] = layout;
      const fs::path d = tmp("layout_" + layout);
      const json meta = render_scene(s, d, {}, &cam);
      EXPECT_EQ(meta["scene"]["layout"], layout);
      EXPECT_GT(meta["scene"]["props_resting"].get<int>(), 2) << layout;
      // Every prop touches its support: its lowest point is at the surface (sunk 0.5 mm) under it.
      EXPECT_GT(meta["scene"]["rest_gap_m"][0].get<double>(), -0.002) << layout;
      EXPECT_LT(meta["scene"]["rest_gap_m"][1].get<double>(), 0.002) << layout;
      EXPECT_LT(meta["post"]["textureless_fraction"].get<double>(), 0.3) << layout;
      EXPECT_GT(meta["psi"]["occupied_bins"].get<int>(), 20) << layout;
      EXPECT_TRUE(fs::exists(d / "albedo.exr"));
      fs::remove_all(d);
    }
  json bad = preset_scene_spec(p, cam, 0, 3, {});
  bad["layout"] = "garden";  // an outdoor layout for an indoor scene
  try {
    render_scene(bad, tmp("bad_layout"), {});
    FAIL();
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("spec.layout"), std::string::npos) << e.what();
  }
  bad = preset_scene_spec(p, cam, 0, 3, {});
  bad["texture_dirs"] = {(simulate::shared_data_dir() / "kodak").string()};
  try {
    render_scene(bad, tmp("bad_textures"), {});
    FAIL();
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("evaluation"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace phasebench::render

namespace phasebench::render {
namespace {

TEST(Render, ABlenderCrashIsRetriedAndTheSceneComesOutTheSame) {
  if (!have_blender()) GTEST_SKIP() << "blender not installed";
  // A stand-in for Blender that dies by SIGSEGV on its first call, then runs the real one.
  const fs::path dir = tmp("crash_once");
  fs::create_directories(dir);
  const fs::path marker = dir / "crashed";
  const fs::path fake = stand_in_blender(dir, "blender-crash-once.sh",
                                         "if [ ! -f '" + marker.string() + "' ]; then touch '" + marker.string() +
                                             "'; kill -SEGV $$; fi\nexec blender \"$@\"\n");
  RenderOptions o;
  o.blender = fake.string();
  json s = base("plane", 16, 8);
  s["distance_m"] = 1.25;
  const json meta = render_scene(s, dir / "scene", o);
  EXPECT_EQ(meta["blender_attempts"], 2);
  EXPECT_TRUE(fs::exists(dir / "scene" / "log-crash1.txt"));
  for (float v : read_image(dir / "scene" / "depth.exr", ReadOptions{{"Z"}}).data) ASSERT_NEAR(v, 1.25, 1e-5);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace phasebench::render

namespace phasebench::render {
namespace {

TEST(RenderSet, ASceneAnotherProcessHoldsIsLeftToItAndWaitedForAtTheEnd) {
  // No Blender needed: a stand-in that records which scene it was asked for and fails, which ends
  // the run at the first scene this process takes on.
  const fs::path dir = tmp("set_busy");
  fs::create_directories(dir);
  const fs::path calls = dir / "calls.txt", fake = recording_blender(dir, calls);
  const auto called = [&] {
    std::ifstream f(calls);
    return std::string(std::istreambuf_iterator<char>(f), {});
  };
  RenderOptions o;
  o.blender = fake.string();
  const fs::path out = dir / "set";
  const auto cam = simulate::load_camera("thesis-kowa");
  auto held = FolderLock::member(out, "quick-0000", "another render", FolderLock::IfBusy::refuse);
  // Scene 0 is another process's: this run goes on to scene 1 without touching it.
  EXPECT_THROW(render_set("quick", 2, out, 0, 1, false, cam, o, 1), Error);
  EXPECT_NE(called().find("quick-0001"), std::string::npos) << called();
  EXPECT_EQ(called().find("quick-0000"), std::string::npos) << called();
  EXPECT_FALSE(fs::exists(out / "items" / "quick-0000"));
  // Only the held scene: the run waits for it, and takes it on once the holder lets go unfinished
  // (it died, say); nothing of the lock is left inside the set.
  fs::remove(calls);
  std::atomic<bool> released{false};
  std::thread t([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    released = true;
    held.reset();
  });
  EXPECT_THROW(render_set("quick", 1, out, 0, 1, true, cam, o, 1), Error);
  EXPECT_TRUE(released);
  t.join();
  EXPECT_NE(called().find("quick-0000"), std::string::npos) << called();
  for (const auto& e : fs::recursive_directory_iterator(out))
    EXPECT_EQ(e.path().filename().string().find(".lock"), std::string::npos) << e.path();
  fs::remove_all(dir);
}

TEST(RenderSet, ResumeKeepsFinishedScenesWhateverTheThreadCount) {
  // No Blender needed: a stand-in that records the scenes it is asked for and fails.
  const fs::path dir = tmp("set_resume_threads");
  fs::create_directories(dir);
  const fs::path calls = dir / "calls.txt", fake = recording_blender(dir, calls);
  RenderOptions o;
  o.blender = fake.string();
  o.threads = 1;
  const auto cam = simulate::load_camera("thesis-kowa");
  const fs::path out = dir / "set", scene = out / "items" / "quick-0000";
  fs::create_directories(scene);
  // A scene finished by a one-thread run.
  std::ofstream(scene / "spec.json") << preset_scene_spec(render_preset("quick"), cam, 0, 1, o).dump(1) << "\n";
  std::ofstream(scene / "meta.json") << "{}\n";
  o.threads = 2;
  const RenderSetReport r = render_set("quick", 1, out, 0, 1, true, cam, o, 1);
  EXPECT_EQ(r.skipped, 1);
  EXPECT_EQ(r.rendered, 0);
  EXPECT_FALSE(fs::exists(calls));
  // Anything else in the spec still counts: another sample count renders the scene again.
  o.samples = 7;
  EXPECT_THROW(render_set("quick", 1, out, 0, 1, true, cam, o, 1), Error);
  EXPECT_TRUE(fs::exists(calls));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace phasebench::render
