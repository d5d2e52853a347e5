#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "phasebench/core/error.h"
#include "phasebench/core/image_io.h"

namespace fs = std::filesystem;
using namespace phasebench;

namespace {
fs::path tmpdir() {
  fs::path d = fs::temp_directory_path() / ("pb_io_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}
Image ramp(int w, int h, std::vector<std::string> names) {
  Image img(w, h, names);
  for (std::size_t i = 0; i < img.data.size(); ++i) img.data[i] = float(i % 97) / 96.0f;
  return img;
}
}  // namespace

TEST(ImageIo, ExrFloatRoundTripKeepsNamedChannelsExactly) {
  Image img = ramp(13, 7, {"R", "G", "B", "Z"});
  img.at(3, 2, 3) = 1e10f;  // Blender's background depth survives as a float
  auto p = tmpdir() / "a.exr";
  write_image(p, img);
  Image back = read_image(p);
  ASSERT_EQ(back.channel_names, img.channel_names);
  EXPECT_EQ(back.data, img.data);
  Image z = read_image(p, {{"Z"}});
  EXPECT_EQ(z.channels, 1);
  EXPECT_EQ(z.at(3, 2), 1e10f);
}

TEST(ImageIo, ExrHalfWithinHalfPrecision) {
  Image img = ramp(9, 5, {"R", "G", "B"});
  auto p = tmpdir() / "h.exr";
  write_image(p, img, {PixelType::Half});
  Image back = read_image(p);
  for (std::size_t i = 0; i < img.data.size(); ++i) EXPECT_NEAR(back.data[i], img.data[i], 1e-3);
}

TEST(ImageIo, Png8And16BitQuantiseAsExpected) {
  Image img = ramp(11, 6, {"R", "G", "B"});
  auto p8 = tmpdir() / "a8.png", p16 = tmpdir() / "a16.png";
  write_image(p8, img, {PixelType::UInt8});
  write_image(p16, img, {PixelType::UInt16});
  Image b8 = read_image(p8), b16 = read_image(p16);
  for (std::size_t i = 0; i < img.data.size(); ++i) {
    EXPECT_NEAR(b8.data[i], img.data[i], 0.5 / 255 + 1e-6);
    EXPECT_NEAR(b16.data[i], img.data[i], 0.5 / 65535 + 1e-7);
  }
}

TEST(ImageIo, MissingCorruptTruncatedAndWrongChannelFilesAreRejected) {
  auto d = tmpdir();
  EXPECT_THROW(read_image(d / "nope.png"), UsageError);
  { std::ofstream(d / "junk.png") << "this is not a png at all"; }
  EXPECT_THROW(read_image(d / "junk.png"), UsageError);
  Image img = ramp(64, 64, {"R", "G", "B"});
  write_image(d / "full.png", img);
  auto size = fs::file_size(d / "full.png");
  fs::copy_file(d / "full.png", d / "cut.png", fs::copy_options::overwrite_existing);
  fs::resize_file(d / "cut.png", size / 2);
  EXPECT_THROW(read_image(d / "cut.png"), UsageError);
  write_image(d / "rgb.exr", img);
  try {
    read_image(d / "rgb.exr", {{"Z"}});
    FAIL();
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("lacks channel Z"), std::string::npos) << e.what();
  }
}

TEST(ImageIo, WritesAreAtomicAndLeaveNoTemporaryFiles) {
  auto d = tmpdir() / "atomic";
  fs::remove_all(d);
  write_image(d / "x.exr", ramp(5, 5, {"Y"}));
  int files = 0;
  for (auto& e : fs::directory_iterator(d)) {
    (void)e;
    ++files;
  }
  EXPECT_EQ(files, 1);
  // A failing write (float pixels into PNG) leaves nothing behind either.
  EXPECT_THROW(write_image(d / "y.png", ramp(5, 5, {"Y"}), {PixelType::Float}), UsageError);
  EXPECT_FALSE(fs::exists(d / "y.png"));
}

TEST(ImageIo, SameImageSameBytes) {
  auto d = tmpdir();
  Image img = ramp(17, 9, {"R", "G", "B"});
  write_image(d / "s1.exr", img);
  write_image(d / "s2.exr", img);
  std::ifstream a(d / "s1.exr", std::ios::binary), b(d / "s2.exr", std::ios::binary);
  std::string sa((std::istreambuf_iterator<char>(a)), {}), sb((std::istreambuf_iterator<char>(b)), {});
  EXPECT_EQ(sa, sb);
}

TEST(ImageIo, GrayPngReadsAsRgbInLinearLight) {
  auto d = tmpdir();
  Image g(4, 4, 1, 0.5f);
  write_image(d / "g.png", g);
  Image rgb = read_linear_rgb(d / "g.png");
  ASSERT_EQ(rgb.channels, 3);
  EXPECT_NEAR(rgb.at(1, 1, 2), srgb_to_linear(128.0f / 255), 1e-6);
}

TEST(Image, SrgbRoundTripAndKnownValues) {
  EXPECT_NEAR(srgb_to_linear(0.5f), 0.214041f, 1e-5);
  EXPECT_NEAR(linear_to_srgb(0.214041f), 0.5f, 1e-5);
  for (float v = 0; v <= 1; v += 0.01f) EXPECT_NEAR(linear_to_srgb(srgb_to_linear(v)), v, 2e-6);
}

TEST(Image, Rotate90FourTimesIsIdentityAndMovesCorners) {
  Image img = ramp(5, 3, {"R", "G"});
  Image r = rotate90(img, 1);
  EXPECT_EQ(r.width, 3);
  EXPECT_EQ(r.height, 5);
  // Counter-clockwise: the top-right pixel goes to the top-left.
  EXPECT_EQ(r.at(0, 0, 1), img.at(4, 0, 1));
  Image back = rotate90(rotate90(rotate90(r, 1), 1), 1);
  EXPECT_EQ(back.data, img.data);
}

// The format comes from the bytes: a PNG named .exr, an empty file, text named .png, a folder and
// a header claiming more pixels than the limit are all refused with a message that says which.
TEST(ImageIo, FormatFromContentAndHeaderLimitsBeforeAllocation) {
  const fs::path d = tmpdir();
  write_image(d / "real.png", ramp(9, 5, {"Y"}));
  fs::copy_file(d / "real.png", d / "fake.exr", fs::copy_options::overwrite_existing);
  auto message = [](const fs::path& p) {
    try {
      read_image(p);
    } catch (const UsageError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(d / "fake.exr").find("holds PNG data"), std::string::npos) << message(d / "fake.exr");
  { std::ofstream(d / "empty.png"); }
  EXPECT_NE(message(d / "empty.png").find("is empty"), std::string::npos) << message(d / "empty.png");
  { std::ofstream(d / "text.png") << "hello, not an image"; }
  EXPECT_NE(message(d / "text.png").find("not a PNG, JPEG or EXR"), std::string::npos);
  EXPECT_NE(message(d).find("is a folder"), std::string::npos);
  // Headers that claim more pixels than the limit (lowered here to 40) are refused.
  setenv("PHASEBENCH_MAX_IMAGE_PIXELS", "40", 1);
  EXPECT_NE(message(d / "real.png").find("claims 9x5 pixels, more than the limit of 40"), std::string::npos) << message(d / "real.png");
  write_image(d / "big.exr", Image(40, 30, 1));
  EXPECT_NE(message(d / "big.exr").find("claims 40x30"), std::string::npos) << message(d / "big.exr");
  unsetenv("PHASEBENCH_MAX_IMAGE_PIXELS");
  const ImageHeader h = read_image_header(d / "real.png");
  EXPECT_EQ(h.format, "png");
  EXPECT_EQ(h.width, 9);
  EXPECT_EQ(h.height, 5);
  EXPECT_EQ(h.channels, 1);
  EXPECT_EQ(h.bits, 8);
  fs::remove_all(d);
}

// EXR stores channels sorted by name; our files come back in the order they were written.
TEST(ImageIo, ExrChannelOrderIsKept) {
  const fs::path d = tmpdir();
  Image img = ramp(4, 3, {"Psi", "C", "A0"});
  write_image(d / "o.exr", img);
  const Image back = read_image(d / "o.exr");
  EXPECT_EQ(back.channel_names, img.channel_names);
  EXPECT_EQ(back.data, img.data);
  EXPECT_THROW(write_image(d / "o.jpg", img), UsageError);  // lossy: refused
  EXPECT_THROW(write_image(d / "o.tiff", img), UsageError);
  fs::remove_all(d);
}
