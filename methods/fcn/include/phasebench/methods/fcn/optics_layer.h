#pragma once
// The imaging stage as the first layer of the network (thesis Ch. 5, Sec. 5.3): ring phase mask ->
// per-channel PSFs for any Psi -> coded patches -> Bayer mosaic -> AWGN and 8-bit quantisation,
// all in LibTorch, differentiable with respect to the mask's ring radii and phases.
//
// The PSF is simulate::Optics's own computation written as tensors (simulate::PsfOperator): the same
// Hankel transform, Gauss-Legendre radial nodes and pixel-area quadrature, in double precision.
// Hard edges (edge_width 0) use simulate's nodes split at the camera's ring edges and reproduce
// channel_psf_raw() to rounding; a learned mask needs soft edges, so the step at each edge becomes
// a logistic of the stated width (in normalised pupil radius) on nodes that do not depend on the
// edges (equal Gauss-Legendre panels).
#include <torch/torch.h>

#include "phasebench/simulate/camera.h"

namespace phasebench::fcn {

struct OpticsLayerOptions {
  int kernel_px = 65;         // odd; PSFs are normalised to unit sum at this size
  double edge_width = 0;      // 0: hard ring edges (fixed mask); > 0: logistic edges, learnable radii
  int panels = 40, nodes_per_panel = 12;  // soft-edge quadrature (480 nodes, spacing <= 0.004)
  bool learn_radii = true, learn_phases = true;
};

class OpticsLayerImpl : public torch::nn::Module {
 public:
  OpticsLayerImpl(const simulate::CameraConfig& camera, OpticsLayerOptions opt);
  // PSFs at the Psi values `psi` ([n], any dtype): [n, channels, k, k] double; unit-sum when
  // `normalise`, else the pixel energies of the PSF (simulate::Optics::channel_psf_raw).
  torch::Tensor forward(const torch::Tensor& psi, bool normalise = true);
  // The mask phase at the radial nodes of channel c's first spectral sample (for plots and tests).
  torch::Tensor mask_profile(const torch::Tensor& rho) const;
  // Keeps the radii inside [0, 1] and in order after an optimiser step.
  void project();
  // The current mask as a camera config (hard edges), and that camera.
  simulate::RingMask mask() const;
  simulate::CameraConfig camera() const;
  const OpticsLayerOptions& options() const { return opt_; }

  torch::Tensor radii, phases;  // [edges], [rings]; radii at 0 or 1 stay fixed (the pupil's centre and rim)

 private:
  struct Sample {
    double weight, psi_scale, mask_scale, norm;
    torch::Tensor rho, rho2, zernike, hankel_t, pixel_t;  // hankel_t [n_rho, n_r], pixel_t [n_r, n_oct]
  };
  simulate::CameraConfig camera_;
  OpticsLayerOptions opt_;
  std::vector<std::vector<Sample>> channels_;
  torch::Tensor octant_index_;  // [k*k] long
  torch::Tensor free_edge_;     // [edges] bool: edges that may move
};
TORCH_MODULE(OpticsLayer);

// Imaging of clean linear RGB contexts [B, 3, S, S] with per-sample PSFs [B, 3, k, k]: the centred
// [B, 3, P, P] crop of the convolution (valid part only; S >= P + k - 1), by FFT.
torch::Tensor image_contexts(const torch::Tensor& contexts, const torch::Tensor& kernels, int patch_px);
// The Bayer mosaic [B, 1, H, W] of [B, 3, H, W] for the CFA, starting at phase (0, 0).
torch::Tensor bayer_mosaic(const torch::Tensor& rgb, simulate::Cfa cfa);
// Sensor read-out in the graph: + N(0, sigma_dn / 255), clip to [0, 1], rounding to the bit depth
// with a straight-through gradient. `gen` seeds the noise.
torch::Tensor sensor_readout(const torch::Tensor& raw, double sigma_dn, int bit_depth, torch::Generator& gen);

}  // namespace phasebench::fcn
