// Hostile input, table-driven: every subcommand against the classes of issue 18 (crashes, inputs
// destroyed, silent wrong results, unclear errors). Each case states the exit code it must give and
// words its message must contain; after the table, every input file must still hold its bytes.
// The summary line (cases per class) is what the issue's closing note quotes.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "phasebench/core/folder_lock.h"
#include "phasebench/core/image_io.h"
#include "phasebench/core/sha256.h"
#include "run_command.h"

namespace fs = std::filesystem;
using phasebench::Image;

namespace {

struct Case {
  std::string cls;   // crash, input-destroyed, silent-wrong, unclear-error
  std::string name;
  std::string args;  // {D} is the fixture folder
  int code;
  std::vector<std::string> words;                       // the message must contain each
  std::function<std::string(const std::string&)> check = {};  // optional: "" when the output is right
};

void write_file(const fs::path& p, const std::string& s) {
  fs::create_directories(p.parent_path());
  std::ofstream f(p, std::ios::binary);
  f << s;
}

std::uint32_t crc32(const std::string& s) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (unsigned char b : s) {
    c ^= b;
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return ~c;
}
std::string be32(std::uint32_t v) { return {char(v >> 24), char(v >> 16), char(v >> 8), char(v)}; }
// A PNG whose header chunk claims w x h 8-bit RGB (no pixel data).
std::string png_header_only(std::uint32_t w, std::uint32_t h) {
  const std::string ihdr = "IHDR" + be32(w) + be32(h) + std::string("\x08\x02\x00\x00\x00", 5);
  const std::string idat = std::string("IDAT") + "\x78\x9c", iend = "IEND";  // a stub of zlib data: the header must be refused first
  return std::string("\x89PNG\r\n\x1a\n", 8) + be32(13) + ihdr + be32(crc32(ihdr)) + be32(2) + idat + be32(crc32(idat)) + be32(0) +
         iend + be32(crc32(iend));
}

Image ramp_rgb(int w, int h) {
  Image img(w, h, std::vector<std::string>{"R", "G", "B"});
  for (int c = 0; c < 3; ++c)
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) img.at(x, y, c) = float(0.1 + 0.8 * (x + 2 * y + 5 * c) / double(w + 2 * h + 10));
  return img;
}
Image depth_map(int w, int h, float v) { return Image(w, h, std::vector<std::string>{"Z"}, v); }

class HostileInput : public ::testing::Test {
 protected:
  static fs::path D;
  static std::map<std::string, std::string> input_hashes;

  static void SetUpTestSuite() {
    D = fs::temp_directory_path() / ("pb_hostile_" + std::to_string(::getpid()));
    fs::remove_all(D);
    fs::create_directories(D);
    const int w = 40, h = 30;
    const Image rgb = ramp_rgb(w, h);
    phasebench::write_image(D / "rgb.png", phasebench::linear_to_srgb(rgb));
    phasebench::write_image(D / "lin.exr", phasebench::srgb_to_linear(phasebench::read_image(D / "rgb.png")));
    Image nan_rgb = rgb;
    nan_rgb.at(3, 2, 1) = std::numeric_limits<float>::quiet_NaN();
    phasebench::write_image(D / "nan.exr", nan_rgb);
    phasebench::write_image(D / "depth.exr", depth_map(w, h, 1.0f));
    Image z = depth_map(w, h, 1.0f);
    z.at(5, 1) = std::numeric_limits<float>::quiet_NaN();
    phasebench::write_image(D / "nan_depth.exr", z);
    z.at(5, 1) = 0.0f;
    phasebench::write_image(D / "zero_depth.exr", z);
    z.at(5, 1) = -2.0f;
    phasebench::write_image(D / "neg_depth.exr", z);
    phasebench::write_image(D / "allnan_depth.exr", depth_map(w, h, std::numeric_limits<float>::quiet_NaN()));
    phasebench::write_image(D / "inf_depth.exr", depth_map(w, h, std::numeric_limits<float>::infinity()));
    phasebench::write_image(D / "depth.png", depth_map(w, h, 0.5f));
    phasebench::write_image(D / "small.png", phasebench::linear_to_srgb(ramp_rgb(20, 10)));
    {
      const std::string png = phasebench::testing::run_shell("cat " + (D / "rgb.png").string()).out;
      write_file(D / "truncated.png", png.substr(0, png.size() / 2));
      write_file(D / "png_named.exr", png);
    }
    write_file(D / "empty.png", "");
    write_file(D / "huge_header.png", png_header_only(20000, 20000));
    write_file(D / "notjson.json", "this is { not json");
    write_file(D / "empty.json", "");
    write_file(D / "unknown_key.json", R"({"psf": {"nonsense_option": 3}})");
    write_file(D / "wrong_type.json", R"({"psf": {"psi": "two"}})");
    write_file(D / "cam_tiny_step.json", R"({"name": "thesis-kowa", "description": "Haim 2017, Ch. 5: Kowa 16 mm lens at F/7 focused at 1.10 m, 1.25 um pixels, two-ring mask r = {0.55, 0.8, 0.8, 1}, phi = {6.2, 12.3} rad at 450 nm", "lens": {"focal_length_mm": 16, "f_number": 7, "focus_distance_m": 1.1}, "sensor": {"pixel_pitch_um": 1.25, "width_px": 1024, "height_px": 512, "cfa": "RGGB", "bit_depth": 8, "noise": {"awgn_sigma_dn": 3}}, "wavelengths_nm": {"R": 600, "G": 530, "B": 450}, "psi_reference_wavelength_nm": 450, "psi": {"min": -4, "max": 10, "step": 1e-09}, "mask": {"radii": [0.55, 0.8, 1.0], "phases_rad": [6.2, 12.3], "glass": "ideal"}})");
    // A source folder with no image, and one with an image, for dataset specs.
    fs::create_directories(D / "empty_src");
    phasebench::write_image(D / "src" / "a.png", phasebench::linear_to_srgb(ramp_rgb(48, 32)));
    write_file(D / "spec_empty.json", R"({"kind": "uniform", "sources": [")" + (D / "empty_src").string() + R"("], "psi": [2]})");
    write_file(D / "spec_seed.json", R"({"kind": "uniform", "sources": [")" + (D / "src").string() + R"("], "psi": [2], "seed": 1.5})");
    write_file(D / "spec.json", R"({"kind": "uniform", "sources": [")" + (D / "src").string() + R"("], "psi": [2], "noise": false})");
    write_file(D / "spec_other.json", R"({"kind": "uniform", "sources": [")" + (D / "src").string() + R"("], "psi": [3], "noise": false})");
    // Suites over a built set.
    auto suite = [&](const std::string& dataset_extra, const std::string& methods, const std::string& extra) {
      return R"({"name": "t", "datasets": [{"dir": ")" + (D / "set").string() + R"(")" + dataset_extra + R"(}], "methods": )" + methods +
             extra + "}";
    };
    const std::string demosaic = R"([{"method": "demosaic"}])";
    write_file(D / "suite_ok.json", suite("", demosaic, ""));
    write_file(D / "suite_limit.json", suite(R"(, "limit": 1.5)", demosaic, ""));
    write_file(D / "suite_limit_str.json", suite(R"(, "limit": "4")", demosaic, ""));
    write_file(D / "suite_dup.json", suite("", R"([{"method": "demosaic"}, {"method": "demosaic"}])", ""));
    write_file(D / "suite_stride.json", suite("", R"([{"method": "omp", "stride": "2"}])", ""));
    write_file(D / "suite_timing.json", suite("", demosaic, R"(, "timing": 3)"));
    write_file(D / "suite_ref.json",
               suite("", demosaic, R"(, "references": [{"dataset": "set", "task": "restore", "method": "demosaic", "source": "x", "psnr_db": "high"}])"));
    write_file(D / "suite_other_spec.json", suite(R"(, "spec": ")" + (D / "spec_other.json").string() + R"(")", demosaic, ""));

    auto r = phasebench::testing::run_phasebench("--log-level error simulate --rgb " + (D / "rgb.png").string() + " --psi 2 --out " + (D / "sim").string());
    ASSERT_EQ(r.code, 0) << r.out;
    r = phasebench::testing::run_phasebench("--log-level error dataset build --spec " + (D / "spec.json").string() + " --out " + (D / "set").string());
    ASSERT_EQ(r.code, 0) << r.out;
    fs::create_symlink(D / "sim" / "raw.png", D / "raw_symlink.png");
    fs::create_hard_link(D / "sim" / "raw.png", D / "raw_hardlink.png");
    fs::create_directories(D / "simin");
    fs::copy_file(D / "rgb.png", D / "simin" / "raw.png");
    write_file(D / "a_file", "x");

    for (const auto& e : fs::recursive_directory_iterator(D))
      if (e.is_regular_file() && !e.is_symlink()) input_hashes[e.path().string()] = phasebench::sha256_file(e.path());
  }
};
fs::path HostileInput::D;
std::map<std::string, std::string> HostileInput::input_hashes;

double json_number(const std::string& out, const std::string& key) {
  std::smatch m;
  if (!std::regex_search(out, m, std::regex("\"" + key + "\": ([-0-9.e+]+|null)"))) return std::nan("");
  return m[1] == "null" ? std::numeric_limits<double>::infinity() : std::stod(m[1]);  // null: identical (inf dB)
}

std::vector<Case> cases() {
  const std::string sim = "simulate --rgb {D}/rgb.png --psi 2 --out {D}/o/sim";
  const std::string restore = "restore --method demosaic --raw {D}/sim/raw.png";
  return {
      // ---- crashes
      {"crash", "threads 100000", "--threads 100000 " + sim, 2, {"--threads", "100000"}},
      {"crash", "threads 1000", "--threads 1000 " + sim, 2, {"--threads"}},
      {"crash", "threads -1", "--threads -1 psi-to-depth --psi 1", 2, {"--threads"}},
      {"crash", "config not JSON", "--config {D}/notjson.json camera", 2, {"notjson.json"}},
      {"crash", "config empty", "--config {D}/empty.json camera", 2, {"empty.json"}},
      {"crash", "mask-search --phase-max below the step", "mask-search --phase-max 0 --max-candidates 1", 2, {"--phase-max"}},
      {"crash", "mask-search --phase-step inf", "mask-search --phase-step inf --max-candidates 1", 2, {"--phase-step"}},
      {"crash", "mask-search --phase-max 1e9", "mask-search --phase-max 1e9 --max-candidates 1", 2, {"--phase-max"}},
      {"crash", "huge PNG header", "metrics --ref {D}/huge_header.png --test {D}/huge_header.png", 2, {"20000x20000"}},
      {"crash", "huge header in simulate", "simulate --rgb {D}/huge_header.png --psi 2 --out {D}/o/huge", 2, {"20000x20000"}},
      // ---- inputs destroyed
      {"input-destroyed", "restore --out = --raw", restore + " --out {D}/sim/raw.png", 2, {"input"}},
      {"input-destroyed", "restore --out symlink to raw", restore + " --out {D}/raw_symlink.png", 2, {"input"}},
      {"input-destroyed", "restore --out hard link to raw", restore + " --out {D}/raw_hardlink.png", 2, {"input"}},
      {"input-destroyed", "refocus --out = --depth", "refocus --rgb {D}/lin.exr --depth {D}/depth.exr --out {D}/depth.exr", 2, {"input"}},
      {"input-destroyed", "refocus --out = --rgb", "refocus --rgb {D}/lin.exr --depth {D}/depth.exr --out {D}/lin.exr", 2, {"input"}},
      {"input-destroyed", "simulate input inside --out", "simulate --rgb {D}/simin/raw.png --psi 2 --out {D}/simin", 2, {"raw.png"}},
      {"input-destroyed", "depth --out = --raw", "depth --method constant-psi --raw {D}/sim/raw.png --out {D}/sim/raw.png", 2, {"--out"}},
      {"input-destroyed", "pointcloud --out = --depth", "pointcloud --rgb {D}/lin.exr --depth {D}/depth.exr --out {D}/depth.exr", 2, {".ply"}},
      {"input-destroyed", "bench --out is a file", "bench --suite {D}/suite_ok.json --out {D}/a_file", 2, {"not a folder"}},
      // {D}/busy is held by this test (below) as another bench would hold it.
      {"input-destroyed", "bench --out another bench is writing", "bench --suite {D}/suite_ok.json --out {D}/busy", 2,
       {"in use by another phasebench process", "busy"}},
      // ... as another training holds {D}/busy, and the name t4-psi8 in {D}/work.
      {"input-destroyed", "train --out another training is writing",
       "train lista --spec " PHASEBENCH_SOURCE_DIR "/configs/lista/t4-psi8.json --out {D}/busy --work {D}/o/work", 2,
       {"train lista --out", "in use by another phasebench process"}},
      {"input-destroyed", "train --work checkpoint another training is writing",
       "train lista --spec " PHASEBENCH_SOURCE_DIR "/configs/lista/t4-psi8.json --out {D}/o/t4 --work {D}/work", 2,
       {"train lista --work", "t4-psi8", "in use by another phasebench process"}},
      {"input-destroyed", "simulate --out another process is writing", "simulate --rgb {D}/rgb.png --psi 2 --out {D}/busy", 2,
       {"simulate --out", "in use by another phasebench process"}},
      {"input-destroyed", "sparse train --out another process is writing", "sparse train --images shared:natural --out {D}/busy", 2,
       {"sparse train --out", "in use by another phasebench process"}},
      {"input-destroyed", "reproduce --out another process is writing", "reproduce imaging --out {D}/busy", 2,
       {"reproduce imaging --out", "in use by another phasebench process"}},
      {"input-destroyed", "fcn prior on a model folder another process is writing", "fcn prior --model {D}/busy --images {D}/busy", 2,
       {"fcn prior --model", "in use by another phasebench process"}},
      {"input-destroyed", "dataset build --out is a file", "dataset build --spec {D}/spec.json --out {D}/a_file", 2, {"not a folder"}},
      // ---- silent wrong results
      {"silent-wrong", "metrics sRGB PNG vs linear EXR", "metrics --json --ref {D}/rgb.png --test {D}/lin.exr", 0, {"\"space\": \"srgb\""},
       [](const std::string& out) { return json_number(out, "psnr_db") > 60 ? "" : "PSNR of the same picture in two encodings is low"; }},
      {"silent-wrong", "metrics linear EXR vs sRGB PNG", "metrics --json --ref {D}/lin.exr --test {D}/rgb.png", 0, {"\"space\": \"linear\""},
       [](const std::string& out) { return json_number(out, "psnr_db") > 60 ? "" : "PSNR of the same picture in two encodings is low"; }},
      {"silent-wrong", "metrics NaN test image", "metrics --ref {D}/lin.exr --test {D}/nan.exr", 2, {"nan", "(3, 2)"}},
      {"silent-wrong", "metrics NaN masked and counted", "metrics --json --mask-non-finite --ref {D}/lin.exr --test {D}/nan.exr", 0,
       {"\"non_finite_masked\": 1"}},
      {"silent-wrong", "fcn flat prior without a recorded one", "depth --method fcn --model default --prior flat --raw {D}/sim/raw.png --out {D}/o/flat.exr",
       2, {"class_prior", "fcn prior"}},
      {"silent-wrong", "metrics depth from a PNG", "metrics --kind depth --ref {D}/depth.png --test {D}/depth.png", 2, {"EXR"}},
      {"silent-wrong", "restore --noise-dn nan", restore + " --noise-dn nan --out {D}/o/r.png", 2, {"--noise-dn"}},
      {"silent-wrong", "restore --noise-dn -3", restore + " --noise-dn -3 --out {D}/o/r.png", 2, {"--noise-dn"}},
      {"silent-wrong", "omp-psi --psi 1e9", "restore --method omp-psi --psi 1e9 --raw {D}/sim/raw.png --out {D}/o/r.png", 2, {"--psi"}},
      {"silent-wrong", "refocus NaN depth", "refocus --rgb {D}/lin.exr --depth {D}/nan_depth.exr --out {D}/o/f.exr", 2, {"(5, 1)", "nan"}},
      {"silent-wrong", "refocus zero depth", "refocus --rgb {D}/lin.exr --depth {D}/zero_depth.exr --out {D}/o/f.exr", 2, {"(5, 1)"}},
      {"silent-wrong", "refocus negative depth", "refocus --rgb {D}/lin.exr --depth {D}/neg_depth.exr --out {D}/o/f.exr", 2, {"(5, 1)"}},
      {"silent-wrong", "refocus NaN RGB", "refocus --rgb {D}/nan.exr --depth {D}/depth.exr --out {D}/o/f.exr", 2, {"(3, 2)"}},
      {"silent-wrong", "refocus PNG depth", "refocus --rgb {D}/lin.exr --depth {D}/depth.png --out {D}/o/f.exr", 2, {"EXR"}},
      {"silent-wrong", "pointcloud all-NaN depth", "pointcloud --rgb {D}/lin.exr --depth {D}/allnan_depth.exr --out {D}/o/p.ply", 2, {"(0, 0)"}},
      {"silent-wrong", "pointcloud all-infinite depth", "pointcloud --rgb {D}/lin.exr --depth {D}/inf_depth.exr --out {D}/o/p.ply", 2, {"empty"}},
      {"silent-wrong", "simulate PNG depth", "simulate --rgb {D}/rgb.png --depth {D}/depth.png --out {D}/o/s", 2, {"EXR"}},
      {"silent-wrong", "simulate --background-m -1", "simulate --rgb {D}/rgb.png --depth {D}/depth.exr --background-m -1 --out {D}/o/s", 2,
       {"--background-m"}},
      {"silent-wrong", "seed -1", "--seed -1 psi-to-depth --psi 1", 2, {"--seed"}},
      {"silent-wrong", "seed 2^64", "--seed 18446744073709551616 psi-to-depth --psi 1", 2, {"--seed"}},
      {"silent-wrong", "seed 1.5", "--seed 1.5 psi-to-depth --psi 1", 2, {"--seed"}},
      {"silent-wrong", "psf as PNG", "psf --psi 2 --out {D}/o/psf.png", 2, {".exr"}},
      {"silent-wrong", "config unknown key", "--config {D}/unknown_key.json psf --psi 2 --out {D}/o/psf.exr", 2, {"nonsense_option"}},
      {"silent-wrong", "config wrong type", "--config {D}/wrong_type.json psf --out {D}/o/psf.exr", 2, {"psi"}},
      {"silent-wrong", "dataset empty source folder", "dataset build --spec {D}/spec_empty.json --out {D}/o/e", 2, {"sources[0]"}},
      {"silent-wrong", "dataset seed 1.5", "dataset build --spec {D}/spec_seed.json --out {D}/o/e", 2, {"seed", "1.5"}},
      {"silent-wrong", "sparse train --photo-encoding gamma", "sparse train --photo-encoding gamma --out {D}/o/d", 2, {"--photo-encoding"}},
      {"silent-wrong", "dataset build --seed", "--seed 3 dataset build --spec {D}/spec.json --out {D}/o/e", 2, {"--seed", "spec"}},
      {"silent-wrong", "suite limit 1.5", "bench --suite {D}/suite_limit.json --out {D}/o/b", 2, {"limit", "1.5"}},
      {"silent-wrong", "suite duplicate method", "bench --suite {D}/suite_dup.json --out {D}/o/b", 2, {"used twice"}},
      {"silent-wrong", "suite spec differs from the built set", "bench --suite {D}/suite_other_spec.json --out {D}/o/b", 2, {"another spec"}},
      // ---- unclear errors
      {"unclear-error", "suite stride string", "bench --suite {D}/suite_stride.json --out {D}/o/b", 2, {"suite.methods[0].stride"}},
      {"unclear-error", "suite limit string", "bench --suite {D}/suite_limit_str.json --out {D}/o/b", 2, {"suite.datasets[0].limit"}},
      {"unclear-error", "suite timing number", "bench --suite {D}/suite_timing.json --out {D}/o/b", 2, {"suite.timing"}},
      {"unclear-error", "suite reference psnr string", "bench --suite {D}/suite_ref.json --out {D}/o/b", 2, {"references[0].psnr_db"}},
      {"unclear-error", "psi-to-depth nan", "psi-to-depth --psi nan", 2, {"--psi"}},
      {"unclear-error", "psi-to-depth inf", "psi-to-depth --psi inf", 2, {"--psi"}},
      {"unclear-error", "psf --psi 1e9", "psf --psi 1e9 --out {D}/o/psf.exr", 2, {"--psi"}},
      {"unclear-error", "psf even size", "psf --psi 2 --size 64 --out {D}/o/psf.exr", 2, {"--size"}},
      {"unclear-error", "mtf negative points", "mtf --psi 2 --points -3", 2, {"--points"}},
      {"unclear-error", "camera psi.step 1e-9", "camera --camera {D}/cam_tiny_step.json", 2, {"psi.step"}},
      {"unclear-error", "truncated PNG", "metrics --ref {D}/truncated.png --test {D}/rgb.png", 2, {"truncated.png"}},
      {"unclear-error", "empty PNG", "metrics --ref {D}/empty.png --test {D}/rgb.png", 2, {"empty.png"}},
      {"unclear-error", "PNG named .exr", "simulate --rgb {D}/png_named.exr --psi 2 --out {D}/o/s", 2, {"png_named.exr"}},
      {"unclear-error", "size mismatch", "metrics --ref {D}/small.png --test {D}/rgb.png", 2, {"20x10", "40x30"}},
      {"unclear-error", "restore unknown extension", restore + " --out {D}/o/r.tiff", 2, {".tiff"}},
      {"unclear-error", "dataset verify missing path", "dataset verify {D}/no-such-set", 2, {"not a folder"}},
      {"unclear-error", "refocus layers 0", "refocus --rgb {D}/lin.exr --depth {D}/depth.exr --layers 0 --out {D}/o/f.exr", 2, {"--layers"}},
      {"unclear-error", "render timeout -1", "render --count 1 --timeout-s -1 --out {D}/o/render", 2, {"--timeout-s"}},
      {"unclear-error", "render-denoise without kept passes", "render-denoise --scene {D} --out {D}/o/rd", 2, {"--keep-passes"}},
      {"unclear-error", "sparse train on Kodak", "sparse train --images shared:kodak --out {D}/o/dict", 2, {"Kodak"}},
      {"unclear-error", "an image given as a camera", "camera --camera {D}/rgb.png", 2, {"binary"}},
      {"unclear-error", "an image given as a suite", "bench --suite {D}/rgb.png --out {D}/o/b", 2, {"binary"}},
      {"unclear-error", "an oracle run outside the harness", "restore --method diffraction-ceiling --raw {D}/sim/raw.png --out {D}/o/r.png", 2,
       {"oracle"}},
      {"unclear-error", "unknown method", "restore --method nope --raw {D}/sim/raw.png --out {D}/o/r.png", 2, {"nope"}},
  };
}

std::string expand(std::string s, const fs::path& d) {
  for (std::size_t p; (p = s.find("{D}")) != std::string::npos;) s.replace(p, 3, d.string());
  return s;
}

TEST_F(HostileInput, EveryCaseGivesItsExitCodeAndNamesWhatToFix) {
  std::map<std::string, int> per_class, failed;
  const phasebench::FolderLock busy(D / "busy", "another bench");
  const auto checkpoint = phasebench::FolderLock::member(D / "work", "t4-psi8", "another training", phasebench::FolderLock::IfBusy::refuse);
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.cls + ": " + c.name);
    const auto r = phasebench::testing::run_phasebench("--log-level error " + expand(c.args, D));
    ++per_class[c.cls];
    bool ok = r.code == c.code;
    EXPECT_EQ(r.code, c.code) << r.out;
    for (const auto& w : c.words) {
      const bool has = r.out.find(w) != std::string::npos;
      ok &= has;
      EXPECT_TRUE(has) << "message lacks \"" << w << "\": " << r.out;
    }
    if (c.check) {
      const std::string why = c.check(r.out);
      ok &= why.empty();
      EXPECT_EQ(why, "") << r.out;
    }
    // An error is one line that starts with "phasebench:" (no stack dump, no raw library exception).
    if (c.code == 2) {
      EXPECT_EQ(r.out.rfind("phasebench:", 0), 0u) << r.out;
      EXPECT_EQ(r.out.find("json.exception"), std::string::npos) << r.out;
    }
    if (!ok) ++failed[c.cls];
  }
  // No input was written over, whatever the case did.
  for (const auto& [path, hash] : input_hashes) EXPECT_EQ(phasebench::sha256_file(path), hash) << path << " was modified";
  std::ostringstream summary;
  int total = 0;
  for (const auto& [cls, n] : per_class) {
    summary << " " << cls << " " << n - failed[cls] << "/" << n;
    total += n;
  }
  std::printf("hostile-input cases:%s (total %d)\n", summary.str().c_str(), total);
}

}  // namespace
