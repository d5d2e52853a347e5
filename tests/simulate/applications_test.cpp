// Refocusing and point clouds (simulate/applications): thin-lens blur circles against the formula,
// refocusing that keeps in-focus content and flat fields, and a PLY whose points follow the pinhole.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "phasebench/core/error.h"
#include "phasebench/core/rng.h"
#include "phasebench/simulate/applications.h"

namespace phasebench::simulate {
namespace {
namespace fs = std::filesystem;

TEST(Refocus, BlurCircleFollowsTheThinLens) {
  const CameraConfig c = load_camera("thesis-kowa");
  EXPECT_NEAR(blur_circle_px(c, 1.8, 1.0, 1.0), 0.0, 1e-9);
  // f = 16 mm, N = 1.8: A = 8.889 mm; focus 1 m: zi = 16.260 mm; object at 2 m: c = A zi (1 - 0.5) / 1 m.
  const double A = 16e-3 / 1.8, zi = 16e-3 * 1.0 / (1.0 - 16e-3);
  EXPECT_NEAR(blur_circle_px(c, 1.8, 1.0, 2.0), A * zi * 0.5 / 1.25e-6, 1e-6);
  EXPECT_NEAR(blur_circle_px(c, 1.8, 1.0, std::numeric_limits<double>::infinity()), A * zi / 1.25e-6, 1e-6);
  EXPECT_THROW(blur_circle_px(c, 1.8, 0.01, 1.0), UsageError);
}

TEST(Refocus, InFocusPlaneIsUnchangedAndFlatFieldsStayFlat) {
  const CameraConfig c = load_camera("thesis-kowa");
  Rng rng(2);
  Image rgb(41, 29, {"R", "G", "B"}), z(41, 29, {"Z"}, 1.5f);
  for (auto& v : rgb.data) v = float(rng.uniform());
  RefocusOptions o;
  o.focus_m = 1.5;
  const Image same = refocus(rgb, z, c, o);
  for (std::size_t i = 0; i < rgb.data.size(); ++i) ASSERT_NEAR(same.data[i], rgb.data[i], 1e-5);
  // A flat field at mixed depths (including infinity and missing depth) stays flat: the layers'
  // blurred coverage adds up to one.
  Image flat(41, 29, {"R", "G", "B"}, 0.3f), mixed(41, 29, {"Z"});
  for (int y = 0; y < 29; ++y)
    for (int x = 0; x < 41; ++x) mixed.at(x, y) = x < 14 ? 0.5f : x < 28 ? std::numeric_limits<float>::infinity() : std::nanf("");
  const Image f = refocus(flat, mixed, c, o);
  for (float v : f.data) ASSERT_NEAR(v, 0.3f, 2e-3);
  // Out of focus content is blurred: far texture loses contrast.
  Image far(41, 29, {"Z"}, 10.f);
  const Image b = refocus(rgb, far, c, o);
  double v0 = 0, v1 = 0;
  for (std::size_t i = 0; i < rgb.data.size(); ++i) v0 += std::pow(rgb.data[i] - 0.5, 2), v1 += std::pow(b.data[i] - 0.5, 2);
  EXPECT_LT(v1, 0.2 * v0);
  EXPECT_THROW(refocus(rgb, Image(3, 3, {"Z"}), c, o), UsageError);
}

TEST(PointCloud, PointsFollowThePinholeModel) {
  const CameraConfig c = load_camera("thesis-kowa");
  Image rgb(21, 11, {"R", "G", "B"}, 1.0f), z(21, 11, {"Z"}, 2.0f);
  z.at(0, 0) = std::numeric_limits<float>::infinity();  // sky: no point
  z.at(1, 0) = std::nanf("");                           // missing: no point
  const fs::path f = fs::temp_directory_path() / ("phasebench_cloud_" + std::to_string(::getpid()) + ".ply");
  const std::size_t n = write_point_cloud(f, rgb, z, c);
  EXPECT_EQ(n, std::size_t(21 * 11 - 2));
  std::ifstream in(f, std::ios::binary);
  std::string all((std::istreambuf_iterator<char>(in)), {});
  const std::size_t end = all.find("end_header\n");
  ASSERT_NE(end, std::string::npos);
  EXPECT_NE(all.find("element vertex " + std::to_string(n)), std::string::npos);
  ASSERT_EQ(all.size() - end - 11, n * 15);
  // The last vertex is pixel (20, 10): x = (20 - 10) * pitch * z / zi, y = (10 - 5) * ..., z = 2.
  float p[3];
  std::memcpy(p, all.data() + all.size() - 15, 12);
  const double zi = c.image_distance_mm() * 1e-3;
  EXPECT_NEAR(p[0], 10 * 1.25e-6 * 2 / zi, 1e-7);
  EXPECT_NEAR(p[1], 5 * 1.25e-6 * 2 / zi, 1e-7);
  EXPECT_FLOAT_EQ(p[2], 2.0f);
  EXPECT_EQ(std::uint8_t(all.back()), 255);  // white in sRGB
  fs::remove(f);
}

}  // namespace
}  // namespace phasebench::simulate
