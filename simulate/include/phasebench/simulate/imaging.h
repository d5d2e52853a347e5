#pragma once
// Coded image formation (thesis Sec. 4.3, 5.4.3): an all-in-focus linear RGB image and its
// quantised Psi map become the image the phase-coded camera forms on the sensor, before the mosaic.
//
// Two layered models, layers ordered back (far, low Psi) to front (near, high Psi):
//   Linear    sum_k h_k * (I . M_k)  -- each object blurred by the kernel of its depth (the
//             thesis); at depth edges the blurred layers neither occlude nor fill, so dark halos
//             and background bleed appear.
//   Occlusion Ikoma et al., ICCP 2021, "Depth from defocus with learned optics" (layered model):
//             l_k = h_k*(I M_k) / E_k, a_k = h_k*M_k / E_k with E_k = h_k * sum_{j<=k} M_j,
//             composited front over back: out = l_k + (1 - a_k) out. The normalisation by the
//             blurred cumulative alpha fills what an occluder hides, so no halos.
//
// Work is done only where the scene needs it, by one of two algorithms chosen per image from a cost
// model (ImagingOptions::algorithm):
//   layers  each occupied Psi bin on its bounding box plus the kernel margin, convolved directly
//           (small kernels) or by FFT (FFTW r2c, one transform size per layer): cheap when each bin
//           covers a compact region (layered synthetic scenes);
//   tiles   the frame in T x T tiles, each transformed once per bin present in the tile plus the
//           kernel margin; the linear model accumulates the products in the frequency domain (one
//           inverse transform per channel and tile), bins with a handful of pixels in a tile are
//           scattered directly, and the kernels' spectra at the tile size are computed once per bin
//           and kept in the PSF cache: cost that follows what each tile holds, for real depth maps
//           whose bins each span the whole frame;
//   lowrank (linear model, asked for by ImagingOptions::lowrank_tolerance) the PSF family as K
//           components per channel, each convolved with the image weighted by its per-pixel
//           coefficient, over the whole frame or in overlap-save tiles (cost model): cost
//           independent of the bins, and continuous Psi.
// Borders are reflective (reflect-101 padding by the largest kernel radius); convolution is
// linear, never circular, where it is read. Work runs in parallel and is combined in a fixed order,
// so the output does not depend on the thread count.
#include <complex>
#include <map>
#include <tuple>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "phasebench/core/image.h"
#include "phasebench/simulate/optics.h"
#include "phasebench/simulate/psf_basis.h"
#include "phasebench/simulate/psi_map.h"

namespace phasebench::simulate {

// The per-channel PSFs of Psi bins, computed on first use and kept; thread-safe. Also keeps the
// kernels' spectra at the transform sizes the tiled algorithm used (up to a memory bound).
class PsfCache {
 public:
  explicit PsfCache(const Optics& optics) : optics_(optics) {}
  const Optics& optics() const { return optics_; }
  void prepare(const std::vector<int>& bins);   // computes the missing ones, in parallel
  const std::vector<Kernel>& kernels(int bin);  // one unit-sum kernel per channel
  int radius(int bin);                          // largest kernel half-size over the channels
  std::size_t size() const;
  // The r2c spectrum (ny x (nx/2+1)) of channel c's kernel of `bin`, centred at the origin.
  std::shared_ptr<const std::vector<std::complex<float>>> spectrum(int bin, int channel, int nx, int ny);
  // The low-rank basis of the whole Psi grid's kernels at this tolerance (psf_basis.h), built on first use.
  const PsfBasis& basis(double tolerance);

 private:
  std::mutex basis_mu_;
  std::map<double, std::unique_ptr<PsfBasis>> bases_;
  const Optics& optics_;
  mutable std::mutex mu_;
  std::map<int, std::unique_ptr<std::vector<Kernel>>> cache_;
  std::map<std::tuple<int, int, int, int>, std::shared_ptr<const std::vector<std::complex<float>>>> spectra_;
  std::size_t spectra_bytes_ = 0;
};

enum class BlurModel { Linear, Occlusion };
BlurModel parse_blur_model(const std::string& s);  // "linear" or "occlusion"
std::string to_string(BlurModel m);

enum class ImagingAlgorithm { Auto, Layers, Tiles };

struct ImagingOptions {
  BlurModel model = BlurModel::Occlusion;
  ImagingAlgorithm algorithm = ImagingAlgorithm::Auto;  // Auto: the cheaper by the cost model
  // tiles and lowrank: the tile side (0: chosen by the cost model; lowrank: a side at least the
  // frame's size transforms the whole frame).
  int tile_px = 0;
  int scatter_max_pixels = 48;  // tiles, linear model: a bin with at most this many pixels in a tile is scattered directly
  // Layers whose largest kernel is at most this many pixels wide are convolved directly, larger
  // ones by FFT (the crossover measured by bench_imaging; 0 forces FFT everywhere).
  int direct_max_kernel_px = 7;
  // Occlusion model: where the blurred cumulative alpha E_k is below this, layer k is absent.
  double min_blurred_alpha = 1e-6;
  // Occlusion model: 1 resolves occlusion between every pair of Psi bins (the exact model); G > 1
  // between groups of G adjacent bins (floor(bin / G)), each group blurred linearly inside and
  // normalised as one layer (imaging.cpp, grouped_occlusion_tile): an approximation that keeps
  // uniform radiance uniform, costs per bin about a third more transforms than the linear model
  // instead of four times, and whose error against the exact model is measured, not bounded.
  int occlusion_group_bins = 1;
  // Linear model through the low-rank PSF basis (psf_basis.h): 0 images with the exact kernel of
  // every bin; > 0 bounds every bin's kernel error in L1, so |out - exact| <= tolerance * max|I|.
  // Cost: per channel K full-frame transforms and one inverse, whatever the depth map holds.
  double lowrank_tolerance = 0;
  // Low-rank only: each pixel imaged at its unquantised Psi (PsiMap::psi_continuous), the basis's
  // coefficients interpolated; error bound PsfBasis::continuous_error().
  bool continuous_psi = false;
};

struct ImagingStats {
  int occupied_bins = 0, fft_layers = 0, direct_layers = 0, pad_px = 0;
  std::string algorithm;       // "layers", "tiles" or "lowrank"
  int lowrank_components = 0;  // lowrank: the basis's rank summed over the channels
  double lowrank_bound = 0;    // lowrank: the largest kernel L1 error over the channels (continuous: its sampled bound)
  int tile_px = 0, tiles = 0;  // tiles, lowrank: their side (lowrank 0: the whole frame) and count
  long long tile_transforms = 0, scattered_pixels = 0;  // tiles: forward transforms of layer windows; pixels scattered directly
  double psf_seconds = 0, blur_seconds = 0;
};

Image form_coded_image(const Image& rgb, const PsiMap& map, PsfCache& psfs, const ImagingOptions& opt = {},
                       ImagingStats* stats = nullptr);

// --- independent references (slow; tests and benchmarks) ---
// The linear model as a spatially varying direct sum in double precision,
// out(p) = sum_q I(q) h_{bin(q)}(p - q) over the reflect-padded image.
Image coded_image_brute_linear(const Image& rgb, const PsiMap& map, PsfCache& psfs);
// The linear model the plain way: every bin of the Psi grid convolved over the whole frame by FFT.
Image coded_image_plain_linear(const Image& rgb, const PsiMap& map, PsfCache& psfs);

// Reflect-101 index into [0, n) for any integer (folds repeatedly, so tiny images work).
int reflect_index(int i, int n);

}  // namespace phasebench::simulate
