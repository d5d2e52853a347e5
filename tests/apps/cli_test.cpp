#include <gtest/gtest.h>

#include "run_command.h"

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "phasebench/core/image_io.h"

namespace fs = std::filesystem;

namespace {
const auto& run = phasebench::testing::run_phasebench;
fs::path tmp() {
  auto d = fs::temp_directory_path() / ("pb_cli_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}
}  // namespace

TEST(Cli, HelpListsSubcommandsAndVersion) {
  auto r = run("--help");
  EXPECT_EQ(r.code, 0);
  for (auto s : {"metrics", "psf", "mtf", "depth-to-psi", "psi-to-depth", "camera"})
    EXPECT_NE(r.out.find(s), std::string::npos) << s;
  EXPECT_EQ(run("--version").code, 0);
  EXPECT_EQ(run("psf --help").code, 0);
}

// Every command starts in milliseconds only while the executable links no heavy library: LibTorch
// and OpenCV's ximgproc (which brings GDAL, Poppler, dnn: 0.08 s and ~120 libraries, met on
// 2026-12-16) belong in plugins loaded on first use, OpenImageIO not at all (README "Start-up").
TEST(Cli, ExecutableLinksNoHeavyLibrary) {
  const auto r = phasebench::testing::run_shell("ldd " + std::string(PHASEBENCH_BINARY));
  ASSERT_EQ(r.code, 0) << r.out;
  for (const char* lib : {"libtorch", "libc10", "opencv_ximgproc", "opencv_dnn", "libgdal", "libOpenImageIO", "libpoppler"})
    EXPECT_EQ(r.out.find(lib), std::string::npos) << lib << " is linked:\n" << r.out;
  EXPECT_NE(r.out.find("libphasebench_core"), std::string::npos) << r.out;  // the check reads the real list
}

TEST(Cli, BadUsageExitsTwoWithOneLine) {
  auto r = run("psf --psi");
  EXPECT_EQ(r.code, 2);
  r = run("no-such-command");
  EXPECT_EQ(r.code, 2);
  r = run("camera --camera nothing-like-this");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("neither a file nor a preset"), std::string::npos) << r.out;
}

TEST(Cli, BadConfigFileNamesTheField) {
  auto d = tmp();
  {
    std::ofstream f(d / "cam.json");
    f << R"({"lens": {"focal_length_mm": 16, "f_number": 7, "focus_distance_m": 1.1},
             "sensor": {"pixel_pitch_um": 1.25}, "mask": {"radii": [0.55, 0.8, 0.7, 1], "phases_rad": [1, 2, 3]}})";
  }
  auto r = run("camera --camera " + (d / "cam.json").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("mask.radii[2]: 0.7 is smaller than radii[1] 0.8"), std::string::npos) << r.out;
}

TEST(Cli, PsfWritesUnitSumOddRgbExr) {
  auto d = tmp();
  auto r = run("psf --camera thesis-kowa --psi 4 --out " + (d / "psf.exr").string() + " --json");
  ASSERT_EQ(r.code, 0) << r.out;
  auto img = phasebench::read_image(d / "psf.exr");
  EXPECT_EQ(img.channel_names, (std::vector<std::string>{"R", "G", "B"}));
  EXPECT_EQ(img.width % 2, 1);
  for (int c = 0; c < 3; ++c) {
    double s = 0;
    for (std::size_t i = 0; i < img.plane_size(); ++i) s += img.plane(c)[i];
    EXPECT_NEAR(s, 1.0, 1e-4);
  }
}

TEST(Cli, MetricsOnIdenticalAndDifferentImages) {
  auto d = tmp();
  phasebench::Image a(20, 20, 3, 0.25f), b = a;
  b.at(3, 3, 1) = 0.75f;
  phasebench::write_image(d / "a.exr", a);
  phasebench::write_image(d / "b.exr", b);
  auto r = run("metrics --ref " + (d / "a.exr").string() + " --test " + (d / "a.exr").string() + " --json");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("\"psnr_db\": null"), std::string::npos) << r.out;
  r = run("metrics --ref " + (d / "a.exr").string() + " --test " + (d / "b.exr").string() + " --json");
  EXPECT_EQ(r.code, 0);
  // One value off by 0.5 among 20 x 20 x 3: MSE = 0.25 / 1200, PSNR = 10 log10(1200 / 0.25) = 36.812 dB.
  const auto at = r.out.find("\"psnr_db\": ");
  ASSERT_NE(at, std::string::npos) << r.out;
  EXPECT_NEAR(std::stod(r.out.substr(at + 11)), 10 * std::log10(1200 / 0.25), 1e-3) << r.out;
}

TEST(Cli, JsonConfigFileSuppliesOptions) {
  auto d = tmp();
  { std::ofstream(d / "run.json") << R"({"psi-to-depth": {"psi": 10, "camera": "thesis-kowa"}})"; }
  auto r = run("--config " + (d / "run.json").string() + " psi-to-depth");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("0.4985"), std::string::npos) << r.out;
}

TEST(Cli, SimulateWritesTheCaptureAndRejectsBadInput) {
  auto d = tmp() / "sim";
  const std::string kodak = std::string(PHASEBENCH_SHARED_DATA) + "/kodak/kodim01.png";
  phasebench::Image z(768, 512, std::vector<std::string>{"Z"}, 1.5f);
  for (int y = 0; y < 100; ++y)
    for (int x = 0; x < 768; ++x) z.at(x, y) = 1e10f;
  phasebench::write_image(tmp() / "z.exr", z);
  auto r = run("--seed 4 simulate --rgb " + kodak + " --depth " + (tmp() / "z.exr").string() + " --out " + d.string() +
               " --model linear --log-level warn");
  ASSERT_EQ(r.code, 0) << r.out;
  for (auto f : {"raw.png", "aif.exr", "coded_rgb.exr", "psi.exr", "labels.png", "depth.exr", "preview.png", "meta.json"})
    EXPECT_TRUE(fs::exists(d / f)) << f;
  EXPECT_NE(r.out.find("\"background_pixels\": 76800"), std::string::npos) << r.out;
  const auto raw = phasebench::read_image(d / "raw.png");
  EXPECT_EQ(raw.channels, 1);
  EXPECT_EQ(raw.width, 768);

  r = run("simulate --rgb " + kodak + " --out " + d.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("--depth, --psi or --psi-map"), std::string::npos) << r.out;
  phasebench::write_image(tmp() / "small.exr", phasebench::Image(10, 10, std::vector<std::string>{"Z"}, 1.0f));
  r = run("simulate --rgb " + kodak + " --depth " + (tmp() / "small.exr").string() + " --out " + d.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("does not match"), std::string::npos) << r.out;
  phasebench::Image bad(768, 512, std::vector<std::string>{"Z"}, -1.0f);
  phasebench::write_image(tmp() / "neg.exr", bad);
  r = run("simulate --rgb " + kodak + " --depth " + (tmp() / "neg.exr").string() + " --out " + d.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("invalid-depth policy"), std::string::npos) << r.out;
}

TEST(Cli, DatasetBuildThenVerify) {
  auto d = tmp() / "ds";
  fs::remove_all(d);
  {
    std::ofstream f(tmp() / "spec.json");
    f << R"({"kind": "hard", "sources": ["shared:natural/brick.png"], "camera": "thesis-kowa"})";
  }
  auto r = run("dataset build --spec " + (tmp() / "spec.json").string() + " --out " + d.string() + " --log-level warn");
  ASSERT_EQ(r.code, 0) << r.out;
  r = run("dataset verify " + d.string() + " --log-level warn");
  EXPECT_EQ(r.code, 0) << r.out;
  fs::remove(d / "items" / "hard-flat" / "raw.png");
  r = run("dataset verify " + d.string() + " --log-level warn");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("missing"), std::string::npos) << r.out;
  {
    std::ofstream f(tmp() / "bad.json");
    f << R"({"kind": "hard", "rotation": 2})";
  }
  r = run("dataset build --spec " + (tmp() / "bad.json").string() + " --out " + d.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("rotation"), std::string::npos) << r.out;
}

namespace {
std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}
}  // namespace

// reproduce: one Table-2 table per condition, the suite's first dataset the primary one (notes.json's
// "table2"), a method restricted to the second condition only in the second table.
TEST(Cli, ReproduceWritesOneTablePerConditionPrimaryFirst) {
  const auto d = tmp() / "reproduce";
  fs::remove_all(d);
  fs::create_directories(d);
  for (const std::string cam : {"thesis-table2", "thesis-kowa"}) {
    std::ofstream f(d / (cam + ".json"));
    f << R"({"kind": "uniform", "name": "brick-)" << cam << R"(", "camera": ")" << cam
      << R"(", "sources": ["shared:natural/brick.png"], "psi": [8], "train_fraction": 0.0, "seed": 1})";
  }
  {
    std::ofstream f(d / "suite.json");
    f << R"({"name": "t", "datasets": [)"
      << R"({"dir": ")" << (d / "brick-thesis-table2").string() << R"(", "spec": ")" << (d / "thesis-table2.json").string() << R"("},)"
      << R"({"dir": ")" << (d / "brick-thesis-kowa").string() << R"(", "spec": ")" << (d / "thesis-kowa.json").string() << R"("}],)"
      << R"("methods": [{"method": "demosaic", "id": "raw-demosaiced"},
                        {"method": "wiener-psi", "id": "wiener-told", "datasets": ["brick-thesis-kowa"]}],
          "timing": {"warmup": 0, "repetitions": 1}, "samples": 0, "seed": 1})";
  }
  const auto r = run("--log-level warn reproduce sparse --suite " + (d / "suite.json").string() + " --out " + (d / "out").string());
  ASSERT_EQ(r.code, 0) << r.out;
  const std::string md = slurp(d / "out" / "table2.md");
  const auto primary = md.find("Table 2 on thesis-table2 (the Table-2 condition)"), beside = md.find("Table 2 on thesis-kowa (kept beside it)");
  ASSERT_NE(primary, std::string::npos) << md;
  ASSERT_NE(beside, std::string::npos) << md;
  EXPECT_LT(primary, beside);
  const auto wiener = md.find("| wiener-told (told Psi) |");
  ASSERT_NE(wiener, std::string::npos) << md;
  EXPECT_GT(wiener, beside) << md;
  EXPECT_EQ(md.find("| wiener-told", wiener + 1), std::string::npos) << "scored on the condition it was restricted from\n" << md;
  const auto notes = nlohmann::json::parse(slurp(d / "out" / "notes.json"));
  EXPECT_EQ(notes["table2_camera"], "thesis-table2");
  EXPECT_TRUE(notes["table2"].contains("raw-demosaiced"));
  EXPECT_FALSE(notes["table2"].contains("wiener-told"));
  EXPECT_EQ(notes["table2_by_dataset"]["brick-thesis-kowa"]["camera"], "thesis-kowa");
  EXPECT_TRUE(notes["table2_by_dataset"]["brick-thesis-kowa"]["rows"].contains("wiener-told"));
  // The two cameras give different raw scores: each table reads its own dataset's entries.
  EXPECT_NE(notes["table2"]["raw-demosaiced"]["psnr_db"]["mean"], notes["table2_by_dataset"]["brick-thesis-kowa"]["rows"]["raw-demosaiced"]["psnr_db"]["mean"]);
}
