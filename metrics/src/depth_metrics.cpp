#include "phasebench/metrics/depth_metrics.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "phasebench/core/error.h"

namespace phasebench::metrics {
namespace {
void check(const Image& a, const Image& b, const Image* mask, const char* what) {
  if (a.width != b.width || a.height != b.height || a.channels != 1 || b.channels != 1)
    throw UsageError(std::string(what) + ": expects two single-channel maps of the same size");
  if (mask && (mask->width != a.width || mask->height != a.height || mask->channels != 1))
    throw UsageError(std::string(what) + ": mask must be one channel of the map's size");
}
}  // namespace

PsiErrors psi_errors(const Image& est, const Image& gt, const Image* mask) {
  check(est, gt, mask, "psi_errors");
  PsiErrors e;
  double sa = 0, s2 = 0;
  for (std::size_t i = 0; i < gt.plane_size(); ++i) {
    if (mask && mask->data[i] <= 0.5f) continue;
    double g = gt.data[i], p = est.data[i];
    if (!std::isfinite(g)) continue;
    if (!std::isfinite(p)) throw UsageError("psi_errors: the estimate holds a non-finite value at pixel (" + std::to_string(i % std::size_t(gt.width)) + ", " +
                                          std::to_string(i / std::size_t(gt.width)) + ")");
    sa += std::fabs(p - g);
    s2 += (p - g) * (p - g);
    ++e.count;
  }
  if (e.count) {
    e.mad = sa / double(e.count);
    e.rmse = std::sqrt(s2 / double(e.count));
  }
  return e;
}

MetricDepthErrors depth_errors(const Image& est, const Image& gt, const Image* mask, double max_valid) {
  check(est, gt, mask, "depth_errors");
  MetricDepthErrors e;
  double rel = 0, sq = 0, lg = 0;
  std::size_t d[3] = {0, 0, 0}, finite = 0;
  for (std::size_t i = 0; i < gt.plane_size(); ++i) {
    if (mask && mask->data[i] <= 0.5f) continue;
    double g = gt.data[i], p = est.data[i];
    if (!std::isfinite(g) || g <= 0 || g >= max_valid) continue;
    if (std::isnan(p) || p <= 0)
      throw UsageError("depth_errors: estimate must be positive (pixel (" + std::to_string(i % gt.width) + ", " + std::to_string(i / gt.width) +
                  ") holds " + std::to_string(p) + ")");
    ++e.count;
    if (!std::isfinite(p) || p >= max_valid) {
      ++e.at_infinity;
      rel += 1.0;
      continue;
    }
    ++finite;
    rel += std::fabs(p - g) / g;
    sq += (p - g) * (p - g);
    double l = std::log(p) - std::log(g);
    lg += l * l;
    double ratio = std::max(p / g, g / p);
    for (int k = 0; k < 3; ++k)
      if (ratio < std::pow(1.25, k + 1)) ++d[k];
  }
  if (e.count) {
    const double n = double(e.count);
    e.abs_rel = rel / n;
    e.mape_percent = 100 * e.abs_rel;
    if (finite) {
      e.rmse_m = std::sqrt(sq / double(finite));
      e.rmse_log = std::sqrt(lg / double(finite));
    }
    for (int k = 0; k < 3; ++k) e.delta[k] = double(d[k]) / n;
  }
  return e;
}

Image depth_edge_band(const Image& psi, int r) {
  const int W = psi.width, H = psi.height;
  auto step = [&](int x0, int y0, int x1, int y1) {
    const float a = psi.at(x0, y0), b = psi.at(x1, y1);
    if (std::isfinite(a) != std::isfinite(b)) return true;
    return std::isfinite(a) && std::fabs(a - b) > kEdgeStepPsi;
  };
  // Edge pixels, then their Chebyshev dilation by r through a summed-area table.
  std::vector<int> sat(std::size_t(W + 1) * std::size_t(H + 1), 0);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const bool e = (x + 1 < W && step(x, y, x + 1, y)) || (x > 0 && step(x, y, x - 1, y)) || (y + 1 < H && step(x, y, x, y + 1)) ||
                     (y > 0 && step(x, y, x, y - 1));
      const std::size_t a = std::size_t(y + 1) * (W + 1) + x + 1;
      sat[a] = int(e) + sat[a - 1] + sat[a - W - 1] - sat[a - W - 2];
    }
  Image band(W, H, {"edge"});
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const int x0 = std::max(0, x - r), x1 = std::min(W, x + r + 1), y0 = std::max(0, y - r), y1 = std::min(H, y + r + 1);
      const int n = sat[std::size_t(y1) * (W + 1) + x1] - sat[std::size_t(y0) * (W + 1) + x1] - sat[std::size_t(y1) * (W + 1) + x0] +
                    sat[std::size_t(y0) * (W + 1) + x0];
      band.at(x, y) = n > 0 ? 1.0f : 0.0f;
    }
  return band;
}

}  // namespace phasebench::metrics
