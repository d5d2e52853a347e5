#include "phasebench/simulate/applications.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <opencv2/imgproc.hpp>

#include "phasebench/core/atomic_file.h"
#include "phasebench/core/error.h"
#include "phasebench/core/json_fields.h"

namespace phasebench::simulate {

double blur_circle_px(const CameraConfig& camera, double f_number, double focus_m, double depth_m) {
  const double f = camera.focal_length_mm * 1e-3, A = f / f_number;
  if (!(focus_m > f)) throw UsageError("refocus: the focus distance must exceed the focal length");
  const double zi = f * focus_m / (focus_m - f);  // sensor distance when focused at focus_m
  const double inv = std::isfinite(depth_m) && depth_m > 0 ? 1.0 / depth_m : 0.0;
  // Similar triangles: c = A zi |1/z_focus - 1/z|.
  return A * zi * std::fabs(1.0 / focus_m - inv) / (camera.sensor.pixel_pitch_um * 1e-6);
}

namespace {
cv::Mat disc(double diameter_px) {
  const double r = std::max(0.5, 0.5 * diameter_px);
  const int h = int(std::ceil(r));
  cv::Mat k(2 * h + 1, 2 * h + 1, CV_32F);
  // Area-weighted disc (4x4 sub-samples per pixel) so small discs change smoothly with the size.
  for (int y = -h; y <= h; ++y)
    for (int x = -h; x <= h; ++x) {
      int in = 0;
      for (int a = 0; a < 4; ++a)
        for (int b = 0; b < 4; ++b) in += std::hypot(x - 0.375 + 0.25 * a, y - 0.375 + 0.25 * b) <= r;
      k.at<float>(y + h, x + h) = float(in) / 16;
    }
  return k / cv::sum(k)[0];
}
}  // namespace

Image refocus(const Image& rgb, const Image& depth, const CameraConfig& camera, const RefocusOptions& opt) {
  if (rgb.channels != 3 || depth.channels < 1 || rgb.width != depth.width || rgb.height != depth.height)
    throw UsageError("refocus: needs linear RGB and a depth map of the same size");
  if (opt.layers < 1) throw UsageError("refocus: layers must be positive");
  const int W = rgb.width, H = rgb.height;
  std::vector<double> c(std::size_t(W) * H), z(c.size());
  double cmax = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const double d = depth.data[i];
    z[i] = std::isfinite(d) && d > 0 ? d : std::numeric_limits<double>::infinity();
    c[i] = std::min(opt.max_blur_px, blur_circle_px(camera, opt.f_number, opt.focus_m, z[i]));
    cmax = std::max(cmax, c[i]);
  }
  // Layers: far to near, by depth; each pixel joins the layer of its depth quantile.
  std::vector<std::size_t> order(c.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return z[a] > z[b]; });
  std::vector<int> layer(c.size());
  const int L = std::min<int>(opt.layers, int(c.size()));
  for (std::size_t k = 0; k < order.size(); ++k) layer[order[k]] = int(k * std::size_t(L) / order.size());
  // Composited colour and coverage; dividing by the coverage at the end removes the dark halo that
  // partial coverage leaves at depth edges (a flat field stays flat).
  cv::Mat out = cv::Mat::zeros(H, W, CV_32FC3), cover = cv::Mat::zeros(H, W, CV_32F);
  for (int l = 0; l < L; ++l) {
    cv::Mat col = cv::Mat::zeros(H, W, CV_32FC3), mask = cv::Mat::zeros(H, W, CV_32F);
    double csum = 0, n = 0;
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        const std::size_t i = std::size_t(y) * W + x;
        if (layer[i] != l) continue;
        mask.at<float>(y, x) = 1;
        col.at<cv::Vec3f>(y, x) = {rgb.at(x, y, 0), rgb.at(x, y, 1), rgb.at(x, y, 2)};
        csum += c[i];
        n += 1;
      }
    if (n == 0) continue;
    const cv::Mat k = disc(csum / n);
    cv::Mat bc, ba;
    cv::filter2D(col, bc, -1, k, {-1, -1}, 0, cv::BORDER_REFLECT);
    cv::filter2D(mask, ba, -1, k, {-1, -1}, 0, cv::BORDER_REFLECT);
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        const float a = std::clamp(ba.at<float>(y, x), 0.f, 1.f);
        out.at<cv::Vec3f>(y, x) = out.at<cv::Vec3f>(y, x) * (1 - a) + bc.at<cv::Vec3f>(y, x);
        cover.at<float>(y, x) = cover.at<float>(y, x) * (1 - a) + a;
      }
  }
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) out.at<cv::Vec3f>(y, x) /= std::max(cover.at<float>(y, x), 1e-6f);
  Image res(W, H, {"R", "G", "B"});
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x)
      for (int ch = 0; ch < 3; ++ch) res.at(x, y, ch) = out.at<cv::Vec3f>(y, x)[ch];
  return res;
}

std::size_t write_point_cloud(const std::filesystem::path& path, const Image& rgb, const Image& depth, const CameraConfig& camera,
                              int stride, double max_depth_m) {
  if (rgb.channels != 3 || rgb.width != depth.width || rgb.height != depth.height)
    throw UsageError("point cloud: needs linear RGB and a depth map of the same size");
  if (stride < 1) throw UsageError("point cloud: stride must be positive");
  const double zi = camera.image_distance_mm() * 1e-3, pitch = camera.sensor.pixel_pitch_um * 1e-6;
  const double cx = 0.5 * (rgb.width - 1), cy = 0.5 * (rgb.height - 1);
  auto srgb8 = [](float v) {
    const double l = std::clamp(double(v), 0.0, 1.0);
    const double s = l <= 0.0031308 ? 12.92 * l : 1.055 * std::pow(l, 1 / 2.4) - 0.055;
    return std::uint8_t(std::lround(255 * s));
  };
  std::string body;
  std::size_t n = 0;
  for (int y = 0; y < rgb.height; y += stride)
    for (int x = 0; x < rgb.width; x += stride) {
      const double z = depth.at(x, y);
      if (!std::isfinite(z) || z <= 0 || z > max_depth_m) continue;
      const float p[3] = {float((x - cx) * pitch * z / zi), float((y - cy) * pitch * z / zi), float(z)};
      const std::uint8_t c[3] = {srgb8(rgb.at(x, y, 0)), srgb8(rgb.at(x, y, 1)), srgb8(rgb.at(x, y, 2))};
      body.append(reinterpret_cast<const char*>(p), sizeof p);
      body.append(reinterpret_cast<const char*>(c), sizeof c);
      ++n;
    }
  if (n == 0)  // nothing to write is an error, not an empty file
    throw UsageError("point cloud: no pixel has a finite depth in (0, " + format_number(max_depth_m) + "] m; the cloud would be empty");
  const std::string header = "ply\nformat binary_little_endian 1.0\ncomment phasebench point cloud (camera frame: x right, y down, z forward, metres)\nelement vertex " +
                             std::to_string(n) + "\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n";
  write_text_atomic(path, header + body);
  return n;
}

}  // namespace phasebench::simulate
