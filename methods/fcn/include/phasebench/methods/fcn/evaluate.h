#pragma once
// Validation of a trained FCN on an `images` set (thesis Sec. 5.5): confusion matrix (Fig. 50),
// top-1 and +-1 accuracy, MAD in Psi (discrete and continuous), MAPE in metres, the error against
// the true Psi, on textureless regions and at depth edges, and MAPE against the focus distance (Fig. 52).
#include <filesystem>
#include <nlohmann/json.hpp>
#include <vector>

#include "phasebench/methods/fcn/network.h"
#include "phasebench/metrics/classification.h"

namespace phasebench::fcn {

struct FcnEvaluation {
  metrics::ConfusionMatrix confusion{1};
  std::size_t pixels = 0, textureless_pixels = 0, edge_pixels = 0;
  int shifts = 1;  // estimate_depth's shift-and-stitch passes per axis
  bool flat_prior = false;  // the model's training Psi prior divided out (DepthModel::flat_prior)
  double mad_discrete = 0, mad_continuous = -1;    // -1: no regression head
  double mape_discrete = 0, mape_continuous = -1;  // percent, finite-depth pixels
  double mad_textureless = 0, mad_textured = 0;    // of the model's best output
  double mad_edge = 0, mad_interior = 0;           // within metrics::kEdgeBandPx of a true Psi step, the rest
  // The discrete confusion on textured pixels away from depth edges only: the population of the
  // classifier's single-Psi test patches, so the two stages' top-1 / +-1 compare like for like.
  metrics::ConfusionMatrix confusion_interior_textured{1};
  // The same two populations, only pixels whose true Psi lies within 0.1 of a class centre (the
  // classifier's patches are imaged at exact class Psi; a rendered Psi of k + 0.5 is a coin toss
  // between k and k + 1 even for a perfect reader): what is left of the top-1 gap is the network's.
  metrics::ConfusionMatrix confusion_class_centre{1}, confusion_class_centre_interior_textured{1};
  std::vector<double> class_psi, mad_by_class;     // by true class, best output
  std::vector<std::pair<float, float>> samples;    // (true, estimated) Psi, a seeded subsample
  struct ItemScore {
    std::string id, source;  // the item and the scene it was imaged from (its quarter turns share it)
    std::size_t pixels = 0;
    double mad = 0;          // best output
  };
  std::vector<ItemScore> items;  // per item, for intervals over scenes
  double seconds_per_mpixel = 0;
  nlohmann::json to_json() const;
};
// Textured / textureless pixels, the depth-edge band, MAPE and the confusion matrix are metrics/'s
// (texture.h, depth_metrics.h, classification.h): the same definitions the leaderboard uses.

FcnEvaluation evaluate_fcn(DepthModel& m, const std::filesystem::path& images_dir, const std::string& split, int shifts = 1);
// MAPE (%) of the sampled Psi errors were the camera focused at each distance (Fig. 52: same
// aperture, Eq. 68 with that focus), skipping pixels whose true or estimated depth is infinite.
std::vector<double> mape_against_focus(const FcnEvaluation& e, const simulate::CameraConfig& camera,
                                       const std::vector<double>& focus_m);
// confusion.png (row-normalised, Fig. 50 layout), confusion.json, error_vs_psi.svg, mape_vs_focus.svg
// and evaluation.json into dir.
void write_evaluation(const FcnEvaluation& e, const simulate::CameraConfig& camera, const std::filesystem::path& dir,
                      const std::string& title);

}  // namespace phasebench::fcn
