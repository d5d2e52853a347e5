#pragma once
// Scoring one method output against one item's ground truth, on metrics/ alone. Restoration: PSNR
// and SSIM in sRGB (range 1; SSIM = mean over R, G, B), PSNR on textured / textureless pixels
// (metrics/texture.h), and the squared sRGB error per integer true-Psi bin. Depth: MAD in Psi, MAPE /
// AbsRel / RMSE / delta1 of the depth in metres (Eq. 68), the confusion matrix of integer Psi classes
// over the camera's range with top-1 and +-1 from it, MAD on textured / textureless pixels, and
// |dPsi| per integer true-Psi bin. Both tasks also split the pixels by distance to a depth edge
// (edge band: within kEdgeBandPx of a step in the true Psi; interior: the rest) and give the
// per-bin error on interior pixels alone (Fig. 36's per-plane scores). Pixels the item marks invalid (valid.png: the depth truth is
// missing there) are not scored for depth; the all-in-focus truth is scored everywhere.
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "phasebench/core/image.h"
#include "phasebench/metrics/classification.h"
#include "phasebench/metrics/depth_metrics.h"
#include "phasebench/simulate/optics.h"

namespace phasebench::bench {

using metrics::depth_edge_band;  // metrics/depth_metrics.h
using metrics::kEdgeBandPx;

struct Truth {
  Image aif, psi, depth;   // linear RGB, Psi, metres
  Image valid;             // empty: every pixel valid
  Image textured;          // metrics::texture_mask of the all-in-focus image
  Image edge_band;         // 1 within kEdgeBandPx of a step in the true Psi (depth_edge_band)
  // Restorations are scored in sRGB (aif is linear light), or, for an item whose meta.json has
  // "photo_encoding": "values" (a photograph's values simulated as intensities), on the values.
  bool score_on_values = false;
};
Truth load_truth(const std::filesystem::path& item_dir);
// A restoration or truth as a picture shows it: sRGB of the light, or for a set imaged on a
// photograph's values ("photo_encoding": "values") the values themselves, clipped to [0, 1]
// (encoding them again would show every value-space image washed out).
Image display_rgb(const Image& rgb, bool on_values);
// Whether a dataset's resolved spec (as its manifest and the leaderboard record it) images values.
bool spec_on_values(const nlohmann::json& spec);

// Integer Psi classes over the camera's range: ceil(psi_min) ... floor(psi_max).
metrics::PsiClasses psi_classes(const simulate::CameraConfig& camera);

struct ItemScore {
  std::map<std::string, double> metrics;               // NaN where undefined (no textured pixel, ...)
  std::map<int, std::pair<double, double>> by_psi;     // integer true Psi -> (sum, pixels)
  std::map<int, std::pair<double, double>> by_psi_interior;  // the same away from depth edges
  std::optional<metrics::ConfusionMatrix> confusion;   // depth only
};
ItemScore score_restore(const Truth& t, const Image& rgb_linear);
ItemScore score_depth(const Truth& t, const Image& psi, const simulate::Optics& optics);

}  // namespace phasebench::bench
