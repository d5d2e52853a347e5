#pragma once
// The depth network (thesis Sec. 5.4, Fig. 48-49). The inner Psi classifier reads a 32x32 raw Bayer
// patch: CONV-BN-ReLU blocks with stride 2 instead of pooling, the first convolution on the raw
// mosaic itself (4x4, stride 2, so every output sees the CFA at the same phase), then a 3x3
// convolution to one score per Psi class on the 2x2 map, averaged. Run fully convolutionally on a
// whole frame the same layers give scores at stride 16; their class probabilities are brought to
// full resolution by a fixed bilinear x16 transposed convolution (as in the FCN paper; Fig. 49), and
// a 1x1 convolution regresses continuous Psi from the probabilities (Sec. 5.4.3). Softmax and the
// regression run at stride 16: interpolating 15 probability maps, or one Psi map, is what full
// resolution costs (full-HD speed).
#include <filesystem>
#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include "phasebench/core/image.h"
#include "phasebench/simulate/camera.h"

namespace phasebench::fcn {

struct NetSpec {
  std::vector<int> widths{16, 32, 64, 64};  // channels of the four stride-2 blocks
  std::vector<double> class_psi;            // the Psi of each class (default -4 ... 10)
  int classes() const { return int(class_psi.size()); }
  nlohmann::json to_json() const;
  static NetSpec from_json(const nlohmann::json& j);  // validated, names the field
};
constexpr int kStride = 16;  // the score map's stride; whole-frame inputs are padded to multiples
// Bilinear x16 of a stride-16 map [B,C,h,w] to [B,C,H,W], aligned with the score cells' centres.
torch::Tensor upsample16(const torch::Tensor& t, std::int64_t H, std::int64_t W);
// For inference (no autograd), written out: upsample16 of a [1,C,h,w] map as [C,H,W] (full HD, one
// map: 16 -> 0.5 ms), and the class (int64 [H,W]) and value (float [H,W]) of its maximum over C
// without the [C,H,W] intermediate (the discrete output: 66 -> 6 ms; bench_fcn BM_FcnStage).
torch::Tensor upsample16_inference(const torch::Tensor& low, std::int64_t H, std::int64_t W);
std::pair<torch::Tensor, torch::Tensor> upsampled_arg_max(const torch::Tensor& low, std::int64_t H, std::int64_t W);
// Exposure normalisation of a raw [B,1,H,W]: the blur cue is relative contrast between colours, not
// brightness, so each pixel is divided by the mean of the mosaic over the 31x31 box around it (about
// the classifier's patch; clipped at the borders), minus one.
torch::Tensor exposure_normalised(const torch::Tensor& raw);

class DepthNetImpl : public torch::nn::Module {
 public:
  explicit DepthNetImpl(NetSpec spec);
  torch::Tensor scores(const torch::Tensor& raw);        // [B,1,H,W] -> [B,C,H/16,W/16]
  // scores() in eval mode with each batch norm folded into its convolution (whole-frame inference).
  torch::Tensor inference_scores(const torch::Tensor& raw);
  torch::Tensor patch_logits(const torch::Tensor& raw);  // [B,1,32,32] -> [B,C]
  torch::Tensor low_probs(const torch::Tensor& raw);     // softmax of the scores, stride 16
  torch::Tensor dense_probs(const torch::Tensor& raw);   // [B,C,H,W]: low_probs interpolated (upsample16)
  torch::Tensor dense_psi(const torch::Tensor& raw);     // [B,1,H,W]: the regression, interpolated
  // Parameters of the inner classifier (pre-trained before the regression).
  std::vector<torch::Tensor> pretrained_parameters();
  const NetSpec& spec() const { return spec_; }

  torch::nn::Sequential body{nullptr};
  torch::nn::Conv2d head{nullptr}, regress{nullptr};

 private:
  NetSpec spec_;
};
TORCH_MODULE(DepthNet);

// A trained model folder: model.pt (weights), model.json (network spec, the camera with the mask
// it was trained for, provenance, the SHA-256 of model.pt, whether the regression head is trained).
struct DepthModel {
  DepthNet net{nullptr};
  simulate::CameraConfig camera;
  bool continuous = false;
  nlohmann::json provenance;
  // Share of the training frames' pixels in each class (model.json "class_prior"; empty where not
  // recorded). The whole-frame stages learn this Psi prior along with the blur.
  std::vector<double> class_prior;
  // Run time, not saved: divide the class probabilities by class_prior (renormalised), i.e. read
  // Psi under a flat prior instead of the training scenes' (label-shift correction).
  bool flat_prior = false;
};
// Non-empty: why the model cannot read raws of `camera` (the one rule, used wherever a model meets
// a camera): a model reads only raws imaged through the optics it was trained for, so any difference
// in lens, sensor sampling, CFA, wavelengths, mask, aberrations or Psi grid is named. The sensor's
// noise and size and the PSF sampling settings may differ.
std::string unsuitable_camera(const DepthModel& m, const simulate::CameraConfig& camera);
void save_model(const DepthModel& m, const std::filesystem::path& dir);
DepthModel load_model(const std::filesystem::path& dir);  // checks the SHA-256; clear errors
// Writes class_prior (one share per class, summing to 1) and where it came from into an existing
// model folder's model.json (atomically; model.pt and its SHA-256 are left as they are).
void record_class_prior(const std::filesystem::path& dir, const std::vector<double>& prior, const nlohmann::json& source);
// The model the CLI and the suites use when none is named: the 180-scene set's learned-mask model
// with the longer continuous stage (models/README.md; learned60-mask-180 is the same network before
// it, `default` the older 60-scene model of the same mask).
inline constexpr const char* kDefaultModel = "learned60-ft-180";
// The model for the discrete output (the class map) when none is named: the same network with the
// class loss kept in its continuous stage (weight 0.25), whose class map is 4 points of top-1 better
// and whose continuous Psi is 1 % worse than kDefaultModel's (README "FCN depth").
inline constexpr const char* kDefaultDiscreteModel = "learned60-cls-180";
std::filesystem::path default_model_dir();  // the source tree's models/fcn/<kDefaultModel>

enum class Output { Discrete, Continuous };
struct DepthEstimate {
  Image psi;         // Psi per pixel (class centres, or the regression)
  Image confidence;  // the winning class's softmax probability
  double seconds = 0;
};
// Whole-frame inference. The raw (one channel, the model camera's CFA from (0, 0)) is padded by
// reflection, which keeps the CFA phase, to multiples of 16; `threads` 0 keeps LibTorch's default.
// shifts 2: shift-and-stitch, the mean of the full-resolution class probabilities of four passes
// with the input moved by {0, 8} px in x and y (even offsets keep the CFA phase; reflected borders),
// an effective stride 8 at four network passes and the class maps materialised (the discrete map
// 10.6x the one-pass time: reports/fcn/shift-and-stitch); 1: one pass (the default).
// With m.flat_prior the scores are lowered by log class_prior before the softmax (an error if the
// model has none recorded).
DepthEstimate estimate_depth(DepthModel& m, const Image& raw, Output out, int threads = 0, int shifts = 1);
// The padded [1, 1, H16, W16] input tensor of a raw image.
torch::Tensor raw_tensor(const Image& raw);

}  // namespace phasebench::fcn
