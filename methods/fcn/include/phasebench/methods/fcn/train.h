#pragma once
// Training the FCN depth estimator with a jointly learned phase mask (thesis Ch. 5), in three stages:
//  1. the inner Psi classifier on the `patches` set's clean contexts, imaged in the graph through the
//     optics layer (mask learned, or fixed), then "hardened": the learned mask is frozen with hard
//     edges (exactly what simulate/ images) and the classifier fine-tuned on it;
//  2. the FCN, discrete: per-pixel softmax over the classes on crops of an `images` set (Blender
//     renders imaged with the learned mask, built here from the spec's renders);
//  3. continuous: a 1x1 convolution initialised by least squares from the class scores to Psi,
//     fine-tuned end to end with L1 (or L2) and a 100x lower learning rate on the pre-trained layers.
// Deterministic for a seed (one LibTorch thread by default; own shuffles; seeded noise). Every
// stage checkpoints and a killed run resumes at the last finished stage/epoch.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "phasebench/methods/fcn/network.h"
#include "phasebench/methods/fcn/optics_layer.h"
#include "phasebench/metrics/classification.h"
#include "phasebench/simulate/camera.h"
#include "phasebench/simulate/dataset.h"

namespace phasebench::fcn {

struct ClassifierOptions {
  int epochs = 10, batch = 128, harden_epochs = 2;
  double learning_rate = 1e-3, decay = 0.85;
  double phase_learning_rate = 0.02, radius_learning_rate = 2e-3;  // mask parameters (Adam)
  std::size_t max_steps = 0;       // > 0: stop early (smoke tests)
  std::size_t max_contexts = 0;    // > 0: train on an evenly spaced subset of this many contexts (learning curves); the test split stays whole
};
struct FcnOptions {
  int epochs = 12, batch = 8, crop_px = 128, crops_per_item = 8;
  double learning_rate = 5e-4, decay = 0.9;
  std::size_t max_steps = 0;
  bool balance_classes = true;  // cross-entropy weights 1/sqrt(class frequency)
  // "one-hot": the class nearest the true Psi; "two-hot": a true Psi between class centres k and
  // k + 1 splits the target between them by its position (the target's mean class Psi is the truth),
  // so a rendered Psi of 3.5 no longer asks for class 3 or 4 alone.
  std::string targets = "one-hot";
};
struct ContinuousOptions {
  int epochs = 6;
  std::string loss = "l1";  // l1 or l2
  double learning_rate = 1e-3, pretrained_factor = 0.01;
  // > 0: the discrete stage's class loss (cross entropy, 1/sqrt-frequency class weights) is added with
  // this weight, so that the class map does not drift while the continuous output is fine-tuned.
  double class_loss_weight = 0;
  std::size_t max_steps = 0;
};

struct FcnTrainSpec {
  std::string name;
  simulate::CameraConfig camera;  // the starting camera and mask
  std::uint64_t seed = 1;
  int threads = 1;
  NetSpec network;
  OpticsLayerOptions optics;      // edge_width > 0 learns the mask
  bool learn_mask = true;
  simulate::DatasetRef patches;             // kind patches with context_px >= kernel_px / 2
  std::filesystem::path images_spec;  // kind images: its sources are the renders; camera replaced by the learned one
  ClassifierOptions classifier;
  FcnOptions fcn;
  ContinuousOptions continuous;
  bool stages_fcn = true;         // false: stop after the classifier (mask studies)
  nlohmann::json resolved;
};
FcnTrainSpec parse_fcn_train_spec(const nlohmann::json& j);
FcnTrainSpec load_fcn_train_spec(const std::filesystem::path& file);

// ---- stage 1: the patch classifier

// Clean contexts of a patches set split ([N, 3, S, S] float) with the set's patch size.
struct PatchContexts {
  torch::Tensor contexts;
  int patch_px = 32;
};
// max > 0: an evenly spaced subset of max contexts (every source keeps its share).
PatchContexts load_contexts(const std::filesystem::path& dir, const std::string& split, std::size_t max = 0);

struct ClassifierReport {
  std::vector<double> train_loss, test_top1, mask_phases_first, mask_radii_first;  // per epoch
  std::vector<nlohmann::json> mask_history;  // {"epoch", "radii", "phases"} per epoch
  double seconds = 0;
  std::size_t steps = 0;
  int resumed_from_epoch = 0;
};
// Top-1 / +-1 / confusion of the classifier on contexts imaged in the graph (every class, no
// rotation, noise from a fixed seed).
metrics::ConfusionMatrix evaluate_classifier(DepthNet& net, OpticsLayer& optics, const PatchContexts& test,
                                             simulate::Cfa cfa, double sigma_dn, std::uint64_t seed);
// The same on the set's own raw patches (imaged by simulate/ with its full-size kernels).
metrics::ConfusionMatrix evaluate_classifier_on_raws(DepthNet& net, const std::filesystem::path& dir, const std::string& split,
                                                     std::size_t max = 0);
// Trains net (and optics' mask when it has trainable parameters). Resumes from `checkpoint`.
ClassifierReport train_classifier(DepthNet& net, OpticsLayer& optics, const PatchContexts& train, const PatchContexts& test,
                                  const ClassifierOptions& opt, simulate::Cfa cfa, double sigma_dn, std::uint64_t seed,
                                  int epochs, const std::filesystem::path& checkpoint, bool progress = true);

// ---- stages 2 and 3: the FCN on whole images

struct ImageSet {
  std::vector<torch::Tensor> raw, psi, valid;  // [1,1,H,W] float; Psi; 1 where the truth counts
  std::vector<std::string> ids;
};
ImageSet load_image_set(const std::filesystem::path& dir, const std::string& split);
struct FcnReport {
  std::vector<double> train_loss;
  double seconds = 0;
  std::size_t steps = 0;
};
// The discrete stage's loss with two-hot targets: weighted cross entropy of log-probabilities logp
// [B,C,H,W] against targets of psi [B,1,H,W] split between the two classes around it (pixels with
// valid <= 0.5 or a non-finite Psi are left out; a pixel's weight is class_weight of its nearest
// class), the weighted mean over pixels as torch's nll_loss with class weights, which it equals at
// class-centre Psi. One-hot targets use nll_loss itself.
torch::Tensor two_hot_loss(const torch::Tensor& logp, const torch::Tensor& psi, const torch::Tensor& valid,
                           const std::vector<double>& class_psi, const torch::Tensor& class_weight);
FcnReport train_fcn_discrete(DepthNet& net, const ImageSet& train, const FcnOptions& opt, std::uint64_t seed,
                             const std::filesystem::path& checkpoint, bool progress = true);
// Least-squares fit of the regression head from the dense class scores (returns the fit's MAD).
double fit_regression_head(DepthNet& net, const ImageSet& train, std::uint64_t seed);
FcnReport train_fcn_continuous(DepthNet& net, const ImageSet& train, const ContinuousOptions& opt, const FcnOptions& crops,
                               std::uint64_t seed, const std::filesystem::path& checkpoint, bool progress = true);

// The whole recipe: builds missing datasets, runs the stages (resuming), writes the model folder
// (model.pt, model.json, camera.json with the learned mask, loss and mask plots, training.json).
// Checkpoints go to `work`; the whole-frame images set, imaged with the learned camera, goes to
// `images_root` (default: `work`) named by the content of its spec and camera, so models that share
// an images spec and end up with the same camera (every fixed-mask model; a resumed classifier)
// share one set instead of building identical ones (14 min each for the 180 renders).
DepthModel train_fcn(const FcnTrainSpec& spec, const std::filesystem::path& out, const std::filesystem::path& work,
                     const std::filesystem::path& images_root = {});
// Share of the pixels of one split of an images set in each class (nearest class centre, as the
// training targets), summed from the items' Psi histograms (meta.json "psi.histogram"; no image read).
std::vector<double> class_prior_of_set(const std::filesystem::path& images_dir, const std::string& split,
                                       const std::vector<double>& class_psi);
// Where train_fcn keeps the images set of `images_spec` imaged through `camera`: images_root /
// images-<digest>, with the camera file images_root / camera-<digest of the camera>.json.
struct ImagesSetLocation {
  std::filesystem::path dir, camera_file;
  nlohmann::json spec;  // the images spec to build, its camera the file above
};
ImagesSetLocation images_set_location(const std::filesystem::path& images_spec, const simulate::CameraConfig& camera,
                                      const std::filesystem::path& images_root);

}  // namespace phasebench::fcn
