#include "phasebench/render/postprocess.h"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "phasebench/core/error.h"
#include "phasebench/core/plugin.h"
#include "phasebench/render/denoise_plugin.h"

namespace phasebench::render {
namespace {
constexpr float kBackground = 1e9f;

// Planar channels <-> one interleaved OpenCV matrix (at the edge of the algorithms, as elsewhere).
cv::Mat to_mat(const Image& img, int first, int count) {
  std::vector<cv::Mat> planes;
  for (int c = first; c < first + count; ++c)
    planes.emplace_back(img.height, img.width, CV_32F, const_cast<float*>(img.plane(c)));
  cv::Mat out;
  cv::merge(planes, out);
  return out;
}

cv::Mat luma_mat(const Image& rgb) {
  cv::Mat y(rgb.height, rgb.width, CV_32F);
  for (std::size_t i = 0; i < rgb.plane_size(); ++i)
    y.ptr<float>()[i] = rgb.channels >= 3 ? 0.299f * rgb.plane(0)[i] + 0.587f * rgb.plane(1)[i] + 0.114f * rgb.plane(2)[i]
                                          : rgb.plane(0)[i];
  return y;
}

cv::Mat local_std(const cv::Mat& y, int window) {
  cv::Mat m, m2;
  cv::boxFilter(y, m, CV_32F, {window, window}, {-1, -1}, true, cv::BORDER_REFLECT);
  cv::boxFilter(y.mul(y), m2, CV_32F, {window, window}, {-1, -1}, true, cv::BORDER_REFLECT);
  cv::Mat var = m2 - m.mul(m);
  cv::max(var, 0.0, var);
  cv::Mat s;
  cv::sqrt(var, s);
  return s;
}

// Pixels within `radius` of a relative depth step above `step`: where two surfaces meet.
cv::Mat depth_edges(const Image& depth, double step = 0.02, int radius = 2) {
  cv::Mat e(depth.height, depth.width, CV_8U, cv::Scalar(0));
  for (int y = 0; y < depth.height; ++y)
    for (int x = 0; x < depth.width; ++x) {
      const float z = depth.at(x, y);
      for (auto [dx, dy] : {std::pair{1, 0}, std::pair{0, 1}}) {
        if (x + dx >= depth.width || y + dy >= depth.height) continue;
        const float w = depth.at(x + dx, y + dy);
        if (std::abs(std::log(std::min(w, kBackground)) - std::log(std::min(z, kBackground))) > step) e.at<uchar>(y, x) = 255;
      }
    }
  cv::dilate(e, e, cv::getStructuringElement(cv::MORPH_RECT, {2 * radius + 1, 2 * radius + 1}));
  return e;
}
}  // namespace

Exposure exposure_stats(const Image& rgb) {
  Exposure e;
  std::size_t clipped = 0, black = 0;
  const std::size_t n = rgb.plane_size();
  for (std::size_t i = 0; i < n; ++i) {
    float mx = 0;
    for (int c = 0; c < rgb.channels; ++c) mx = std::max(mx, rgb.plane(c)[i]);
    clipped += mx >= 1.0f;
    black += mx < 0.5f / 255.0f;
  }
  e.clipped_fraction = n ? double(clipped) / double(n) : 0;
  e.black_fraction = n ? double(black) / double(n) : 0;
  return e;
}

Exposure auto_expose(Image& rgb, double target, double percentile) {
  if (!(target > 0) || !(percentile > 0 && percentile <= 1)) throw UsageError("auto_expose: target > 0, percentile in (0, 1]");
  std::vector<float> mx(rgb.plane_size());
  for (std::size_t i = 0; i < mx.size(); ++i) {
    float m = 0;
    for (int c = 0; c < rgb.channels; ++c) m = std::max(m, rgb.plane(c)[i]);
    mx[i] = m;
  }
  if (mx.empty()) return {};
  const std::size_t k = std::min(mx.size() - 1, std::size_t(percentile * double(mx.size() - 1)));
  std::nth_element(mx.begin(), mx.begin() + std::ptrdiff_t(k), mx.end());
  const double level = mx[k];
  // A black frame stays black (nothing to expose); otherwise the scale is bounded so a frame of a
  // few hot pixels cannot be blown up by 10^6.
  const double scale = level > 1e-8 ? std::clamp(target / level, 1e-4, 1e4) : 1.0;
  for (float& v : rgb.data) v = float(v * scale);
  Exposure e = exposure_stats(rgb);
  e.scale = scale;
  return e;
}

namespace {
// The guide of the joint bilateral filter: normal x, y and weighted log depth, so that smoothing
// stops at creases and object edges.
cv::Mat guide_mat(const Image& normal, const Image& depth, double depth_weight) {
  Image guide(normal.width, normal.height, 3);
  for (std::size_t i = 0; i < guide.plane_size(); ++i) {
    guide.plane(0)[i] = normal.plane(0)[i];
    guide.plane(1)[i] = normal.plane(1)[i];
    guide.plane(2)[i] = float(depth_weight * std::log(std::clamp(depth.plane(0)[i], 1e-3f, kBackground)));
  }
  return to_mat(guide, 0, 3);
}

// OpenCV's joint bilateral filter of a 3-channel image, from a plugin (its library's dependencies
// would slow every command's start). Returns interleaved float RGB.
cv::Mat joint_bilateral(const Image& src_img, const cv::Mat& g, int diameter, double sigma_guide, double sigma_space) {
  const cv::Mat src = to_mat(src_img, 0, 3);
  cv::Mat dst(src_img.height, src_img.width, CV_32FC3);
  const auto filter = reinterpret_cast<JointBilateralFn>(plugin_symbol(kDenoisePlugin, kJointBilateralSymbol));
  const JointBilateralCall call{g.ptr<float>(), src.ptr<float>(), dst.ptr<float>(), src_img.width, src_img.height,
                                diameter, sigma_guide, sigma_space};
  char error[512] = {};
  if (filter(&call, error, int(sizeof error)) != 0) throw Error(std::string("denoise: joint bilateral filter: ") + error);
  return dst;
}

void check_same_size(const Image& rgb, std::initializer_list<const Image*> others, const char* what) {
  if (rgb.channels != 3) throw Error(std::string(what) + ": rgb must have 3 channels");
  for (const Image* o : others)
    if (o->width != rgb.width || o->height != rgb.height || o->channels < 1) throw Error(std::string(what) + ": passes of different sizes");
}
}  // namespace

Image denoise_with_guides(const Image& rgb, const Image& albedo, const Image& normal, const Image& depth,
                          const DenoiseOptions& opt) {
  if (rgb.channels != 3 || albedo.channels != 3 || normal.channels != 3 || depth.channels < 1 ||
      rgb.width != albedo.width || rgb.width != normal.width || rgb.width != depth.width || rgb.height != albedo.height ||
      rgb.height != normal.height || rgb.height != depth.height)
    throw Error("denoise_with_guides: rgb, albedo and normal must be 3-channel images of one size, depth of the same size");
  const int w = rgb.width, h = rgb.height;
  const std::size_t n = rgb.plane_size();
  Image illum(w, h, 3);
  for (std::size_t i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) illum.plane(c)[i] = rgb.plane(c)[i] / std::max(albedo.plane(c)[i], float(opt.albedo_floor));
  const cv::Mat dst = joint_bilateral(illum, guide_mat(normal, depth, opt.depth_weight), opt.diameter_px, opt.sigma_guide, opt.sigma_space_px);
  Image out(w, h, rgb.channel_names);
  for (int y = 0; y < h; ++y) {
    const float* row = dst.ptr<float>(y);
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c)
        out.at(x, y, c) = std::max(0.0f, row[3 * x + c]) * std::max(albedo.at(x, y, c), float(opt.albedo_floor));
  }
  return out;
}

Image denoise_light_paths(const Image& rgb, const LightPasses& lp, const Image& normal, const Image& depth, const DenoiseOptions& opt) {
  check_same_size(rgb, {&lp.diffuse_direct, &lp.diffuse_indirect, &lp.diffuse_color, &lp.glossy_direct, &lp.glossy_indirect,
                        &lp.glossy_color, &normal, &depth}, "denoise_light_paths");
  const int w = rgb.width, h = rgb.height;
  const cv::Mat g = guide_mat(normal, depth, opt.depth_weight);
  // Each light is filtered as light (no surface colour in it): the texture stays in the colours.
  Image glossy(w, h, 3);
  for (std::size_t i = 0; i < glossy.data.size(); ++i) glossy.data[i] = lp.glossy_direct.data[i] + lp.glossy_indirect.data[i];
  const cv::Mat ind = joint_bilateral(lp.diffuse_indirect, g, opt.diameter_px, opt.sigma_guide, opt.sigma_space_px);
  const cv::Mat glo = joint_bilateral(glossy, g, opt.diameter_px, opt.sigma_guide, opt.sigma_space_px);
  const bool filter_direct = opt.direct_sigma_space_px > 0;
  const cv::Mat dir = filter_direct ? joint_bilateral(lp.diffuse_direct, g, opt.direct_diameter_px, opt.direct_sigma_guide, opt.direct_sigma_space_px)
                                    : to_mat(lp.diffuse_direct, 0, 3);
  Image out(w, h, rgb.channel_names);
  for (int y = 0; y < h; ++y) {
    const float *ri = ind.ptr<float>(y), *rg = glo.ptr<float>(y), *rd = dir.ptr<float>(y);
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) {
        const float dc = lp.diffuse_color.at(x, y, c), gc = lp.glossy_color.at(x, y, c);
        // What the six passes do not hold (emission, the world seen directly, transmission) stays as rendered.
        const float rest = rgb.at(x, y, c) - dc * (lp.diffuse_direct.at(x, y, c) + lp.diffuse_indirect.at(x, y, c)) - gc * glossy.at(x, y, c);
        const float v = dc * (rd[3 * x + c] + ri[3 * x + c]) + gc * rg[3 * x + c] + rest;
        out.at(x, y, c) = std::max(0.0f, v);
      }
  }
  return out;
}

double textureless_fraction(const Image& albedo, const Image& depth, int window, double threshold) {
  if (albedo.width != depth.width || albedo.height != depth.height) throw Error("textureless_fraction: albedo and depth sizes differ");
  const cv::Mat s = local_std(luma_mat(albedo), window);
  std::size_t fg = 0, flat = 0;
  for (int y = 0; y < albedo.height; ++y)
    for (int x = 0; x < albedo.width; ++x) {
      if (!(depth.at(x, y) < kBackground)) continue;
      ++fg;
      flat += s.at<float>(y, x) < threshold;
    }
  return fg ? double(flat) / double(fg) : 0.0;
}

double correlation_length_px(const Image& gray, int max_lag_px) {
  const int w = gray.width, h = gray.height;
  if (w < 2 * max_lag_px) max_lag_px = std::max(1, w / 2);
  double mean = 0;
  for (std::size_t i = 0; i < gray.plane_size(); ++i) mean += gray.plane(0)[i];
  mean /= double(gray.plane_size());
  auto corr = [&](int lag) {
    double s = 0;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x + lag < w; ++x) s += (gray.at(x, y) - mean) * (gray.at(x + lag, y) - mean);
    return s / double(h * (w - lag));
  };
  const double c0 = corr(0);
  if (!(c0 > 0)) return max_lag_px;
  double prev = 1.0;
  for (int lag = 1; lag <= max_lag_px; ++lag) {
    const double c = corr(lag) / c0;
    if (c < 0.5) return lag - 1 + (prev - 0.5) / (prev - c);  // interpolated crossing
    prev = c;
  }
  return max_lag_px;
}

nlohmann::json compare_renders(const Image& a, const Image& b, const Image& depth, const Image* reference, const Image* albedo) {
  if (!a.same_shape(b) || a.width != depth.width || a.height != depth.height || (reference && !a.same_shape(*reference)))
    throw Error("compare_renders: renders of different sizes");
  const cv::Mat edges = depth_edges(depth);
  const cv::Mat texture = local_std(luma_mat(albedo ? *albedo : reference ? *reference : a), 7);
  struct Acc {
    double s = 0, s2 = 0, bias = 0, err2 = 0, cross = 0;
    std::size_t n = 0;
  } all, edge, textured, flat;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      const bool is_edge = edges.at<uchar>(y, x) != 0, is_tex = !is_edge && texture.at<float>(y, x) >= 0.02f;
      for (int c = 0; c < a.channels; ++c) {
        const double d = 255.0 * (a.at(x, y, c) - b.at(x, y, c));
        const double bias = reference ? 255.0 * (a.at(x, y, c) - reference->at(x, y, c)) : 0.0;
        const double bias_b = reference ? 255.0 * (b.at(x, y, c) - reference->at(x, y, c)) : 0.0;
        for (Acc* acc : {&all, is_edge ? &edge : is_tex ? &textured : &flat}) {
          acc->s += d;
          acc->s2 += d * d;
          acc->bias += bias;
          acc->err2 += bias * bias;
          acc->cross += bias * bias_b;
          ++acc->n;
        }
      }
    }
  auto summary = [&](const Acc& acc) {
    nlohmann::json j = {{"pixels", acc.n / std::size_t(std::max(1, a.channels))}};
    if (acc.n > 1) {
      const double m = acc.s / double(acc.n), var = acc.s2 / double(acc.n) - m * m;
      j["noise_dn"] = std::sqrt(std::max(var, 0.0) / 2.0);
      if (reference) {
        j["bias_dn"] = acc.bias / double(acc.n);
        // Error against the reference, and its part that both seeds share: E[(a - ref)(b - ref)]
        // holds no render noise (independent between seeds), only what the denoiser changed in
        // every render alike (shading smoothed away, a halo at an edge): local bias, not its mean.
        j["error_rms_dn"] = std::sqrt(acc.err2 / double(acc.n));
        j["systematic_rms_dn"] = std::sqrt(std::max(acc.cross / double(acc.n), 0.0));
      }
    }
    return j;
  };
  nlohmann::json out = {{"all", summary(all)}, {"edges", summary(edge)}, {"textured", summary(textured)}, {"flat", summary(flat)}};
  if (reference) {
    // Texture power kept, per band of a difference-of-Gaussians pyramid: E[band(a) band(b)] (the
    // seeds' noise is independent, so it drops out) over E[band(ref)^2], on textured pixels.
    const cv::Mat ya = luma_mat(a), yb = luma_mat(b), yr = luma_mat(*reference);
    nlohmann::json bands = nlohmann::json::array();
    double lo = 0;
    for (double sigma : {1.0, 2.0, 4.0}) {
      auto band = [&](const cv::Mat& m) {
        cv::Mat g1, g2;
        if (lo > 0) cv::GaussianBlur(m, g1, {0, 0}, lo); else g1 = m.clone();
        cv::GaussianBlur(m, g2, {0, 0}, sigma);
        return cv::Mat(g1 - g2);
      };
      const cv::Mat ba = band(ya), bb = band(yb), br = band(yr);
      double cross = 0, ref = 0;
      for (int y = 0; y < a.height; ++y)
        for (int x = 0; x < a.width; ++x)
          if (edges.at<uchar>(y, x) == 0 && texture.at<float>(y, x) >= 0.02f) {
            cross += double(ba.at<float>(y, x)) * bb.at<float>(y, x);
            ref += double(br.at<float>(y, x)) * br.at<float>(y, x);
          }
      bands.push_back({{"band_sigma_px", nlohmann::json::array({lo, sigma})}, {"texture_power_ratio", ref > 0 ? cross / ref : 0.0}});
      lo = sigma;
    }
    out["texture_power"] = bands;
  }
  return out;
}

}  // namespace phasebench::render
