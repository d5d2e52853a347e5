#pragma once
// Depth errors. A pixel counts when the mask (if any) marks it valid and the ground truth is finite
// and in (0, max_valid_depth_m): Blender marks background with 1e10 m, so sky is excluded by default.
#include <cstddef>

#include "phasebench/core/image.h"

namespace phasebench::metrics {

struct PsiErrors {
  std::size_t count = 0;
  double mad = 0;   // mean |psi_est - psi_gt|
  double rmse = 0;  // sqrt(mean (psi_est - psi_gt)^2)
};

// An estimate at infinity (+inf, or at/beyond max_valid_depth_m) where the truth is finite counts as
// a relative error of 1 (100 %) in MAPE and AbsRel, fails every delta, and is left out of the RMSEs
// (which it would make infinite); `at_infinity` says how many. NaN or non-positive estimates are
// errors (a method's bug, not a far guess).
struct MetricDepthErrors {
  std::size_t count = 0;
  std::size_t at_infinity = 0;
  double mape_percent = 0;  // 100 * mean |z_est - z_gt| / z_gt
  double abs_rel = 0;       // mean |z_est - z_gt| / z_gt
  double rmse_m = 0;
  double rmse_log = 0;      // sqrt(mean (ln z_est - ln z_gt)^2)
  double delta[3] = {0, 0, 0};  // fraction with max(z_est/z_gt, z_gt/z_est) < 1.25^k, k = 1, 2, 3
};

PsiErrors psi_errors(const Image& est, const Image& gt, const Image* mask = nullptr);
MetricDepthErrors depth_errors(const Image& est_m, const Image& gt_m, const Image* mask = nullptr,
                               double max_valid_depth_m = 1e9);

// 1 where a pixel lies within `radius` px (Chebyshev) of a step of more than kEdgeStepPsi in Psi
// between 4-neighbours (a non-finite Psi next to a finite one is a step too): depth edges, where a
// blur estimate mixes two depths; the rest is the interior. The step is 5 of the 0.1 Psi bins: a
// floor or wall receding in depth changes by one bin every few pixels (about 0.06 Psi per pixel
// at 512x256), which is no edge; an object boundary jumps by whole units.
constexpr int kEdgeBandPx = 16;  // one FCN score cell
constexpr float kEdgeStepPsi = 0.5f;
Image depth_edge_band(const Image& psi, int radius = kEdgeBandPx);

}  // namespace phasebench::metrics
