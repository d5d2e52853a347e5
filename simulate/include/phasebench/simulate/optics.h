#pragma once
// Phase-coded pupil optics (thesis Ch. 2.1 and 3): the generalised pupil with defocus Psi*rho^2
// (Eq. 19-21), ring phase mask (Eq. 37-39), Zernike aberrations (Eq. 22-23, Table 1), and the
// incoherent PSF h = |F{P}|^2 (Eq. 9, 12, 43) on the sensor's pixel grid, exactly.
//
// Sampling. The PSF is evaluated at the sensor pitch for every wavelength without FFT rescaling:
// for radially symmetric pupils by a Hankel transform (piecewise Gauss-Legendre in rho, split at
// every ring edge, so edges are integrated exactly), for general pupils by a matrix Fourier
// transform at the exact output coordinates. Each pixel integrates the intensity over its area
// (Gauss-Legendre, Q x Q nodes, Q chosen from the optical cutoff). Lengths are in pixels below.
#include <Eigen/Dense>
#include <complex>
#include <string>
#include <vector>

#include "phasebench/core/image.h"
#include "phasebench/simulate/camera.h"

namespace phasebench::simulate {

// One odd square kernel, centred on its middle pixel, row-major.
struct Kernel {
  int size = 0;
  std::vector<double> v;
  double captured_energy = 0;  // share of the PSF's total energy inside the kernel before normalising
  double sum() const;
  double at(int x, int y) const { return v[std::size_t(y) * size + x]; }
};

// The wavelength samples of a channel (one for monochromatic channels), weights summing to 1.
struct SpectralSample {
  double wavelength_nm, weight;
};

// Radial quadrature of the pupil: nodes rho in (0, 1) and weights.
struct RadialQuadrature {
  std::vector<double> rho, weight;
};
// Gauss-Legendre with `nodes` nodes on each of `panels` equal panels of [0, 1]: nodes that do not
// depend on the ring edges, for pupils whose edges move (methods/fcn learns them).
RadialQuadrature panel_quadrature(int panels, int nodes);

// The symmetric-pupil PSF of one channel written as explicit linear algebra, so that another
// implementation (methods/fcn's differentiable optics layer) can evaluate it with the same nodes and
// pixel quadrature. For each spectral sample, with the pupil P_j = exp(i phase(rho_j)),
//   phase(rho) = psi_scale (Psi rho^2 + zernike_ref(rho)) + mask_scale mask_ref(rho),
//   kernel_octant = weight * norm * pixel * |hankel * P|^2,
// and the full size x size kernel is kernel_octant[octant_of_pixel] (the PSF has the square's
// eight-fold symmetry). Equals channel_psf_raw() for the same size and nodes.
struct PsfOperator {
  int size = 0;
  std::vector<int> octant_of_pixel;  // size*size, row-major -> index into the octant rows
  struct Sample {
    double wavelength_nm = 0, weight = 0, psi_scale = 0, mask_scale = 0, norm = 0;
    std::vector<double> rho, zernike_ref;  // nodes and the Zernike phase there at the reference wavelength
    Eigen::MatrixXd hankel;                // n_r x n_rho, quadrature weights included
    Eigen::MatrixXd pixel;                 // n_octant x n_r: pixel-area quadrature of the interpolated intensity
  };
  std::vector<Sample> samples;
};

class Optics {
 public:
  explicit Optics(CameraConfig cfg);
  const CameraConfig& config() const { return cfg_; }

  // --- geometry (Eq. 20 and 68) ---
  // Psi = (pi R^2 / lambda_ref) (1/z - 1/z_focus); z = +inf gives psi_infinity().
  double psi_from_depth(double depth_m) const;
  double depth_from_psi(double psi) const;  // +inf where Psi <= psi_infinity()
  double psi_infinity() const;
  // Working range: the depths Psi = psi_max and psi_min map to (near, far; far may be +inf).
  double near_limit_m() const { return depth_from_psi(cfg_.psi_max); }
  double far_limit_m() const { return depth_from_psi(cfg_.psi_min); }

  // --- per-wavelength constants ---
  double psi_scale(double lambda_nm) const { return cfg_.psi_reference_wavelength_nm / lambda_nm; }  // Eq. 40
  double mask_phase_scale(double lambda_nm) const;  // Eq. 37-39: (lref/l)(n(l)-1)/(n(lref)-1)
  // s = lambda z_i / R in pixels: the pupil-to-image length scale.
  double length_scale_px(double lambda_nm) const;
  // Incoherent cutoff f_c = 2R/(lambda z_i) in cycles per pixel.
  double cutoff_cycles_per_px(double lambda_nm) const { return 2.0 / length_scale_px(lambda_nm); }
  const std::vector<SpectralSample>& spectrum(int channel) const { return spectra_[channel]; }
  int channel_count() const { return int(spectra_.size()); }

  // Pupil phase (radians) at normalised (rho, theta), for Psi at the reference wavelength.
  double pupil_phase(double rho, double theta, double psi, double lambda_nm) const;
  double mask_phase_ref(double rho) const;  // the ring mask's phase at the reference wavelength
  bool radially_symmetric() const { return symmetric_; }

  // --- PSFs ---
  // Unit-sum kernel, sized by the energy rule of cfg.psf (or exactly `size` if size > 0).
  Kernel channel_psf(int channel, double psi, int size = 0) const;
  // Unnormalised kernel of a fixed size (the true pixel energies of the PSF) and, optionally, its
  // analytic derivative d/dPsi (Eq. 44-46).
  Kernel channel_psf_raw(int channel, double psi, int size, Kernel* derivative = nullptr) const;
  // All channels at one Psi, each unit-sum, padded to a common odd size; channel names R, G, B.
  Image psf_image(double psi) const;
  // The PSF bank: every Psi of the config's grid (psi_min : psi_step : psi_max) for every channel,
  // bank[k][c] at psi_at(k). Parallel over Psi; deterministic.
  std::vector<std::vector<Kernel>> psf_bank() const;
  // Forces the general matrix-Fourier-transform path (tests compare it with the Hankel path).
  void force_mft(bool on) { force_mft_ = on; }
  int pixel_quadrature_nodes() const { return q_; }
  // Pupil grid of the MFT path: fine enough for the largest |Psi| (phase step per cell <= pi/8);
  // throws rather than alias when that would exceed 4096 samples.
  int pupil_samples_mft(double lambda_nm, int size, double psi_abs) const;

  // Coherent field A(r) (and dA/dPsi) of one wavelength at radii in pixels, radially symmetric
  // pupils only; the intensity is |A|^2 / (pi s^2) per pixel^2.
  void radial_field(double lambda_nm, double psi, const std::vector<double>& r_px, std::vector<std::complex<double>>& a,
                    std::vector<std::complex<double>>* da) const;
  // Highest phase rate in rho of the Hankel integrand (sets the Gauss-Legendre node count).
  double hankel_phase_rate(double lambda_nm, double r_max_px, double psi_abs) const;

  // Point-sampled intensity (per pixel area, unit total energy) of one wavelength at radii in pixels;
  // radially symmetric pupils only. Used to locate Airy zeros and for radial profiles.
  std::vector<double> radial_intensity(double lambda_nm, double psi, const std::vector<double>& r_px) const;

  // Optical transfer function at spatial frequency (fx, fy) in cycles per pixel, from the pupil
  // autocorrelation (Eq. 13-14); with_pixel multiplies by the pixel aperture's sinc.
  std::complex<double> otf(int channel, double psi, double fx, double fy, bool with_pixel = false) const;

  // The PSF of channel_psf_raw(channel, Psi, size) as linear algebra (radially symmetric pupils).
  // nodes == nullptr: channel_psf_raw()'s own (Gauss-Legendre split at the ring edges, sized for the
  // config's Psi range); otherwise the given nodes (e.g. panel_quadrature for moving edges).
  PsfOperator psf_operator(int channel, int size, const RadialQuadrature* nodes = nullptr) const;

 private:
  using RadialNodes = RadialQuadrature;  // Gauss-Legendre, split at ring edges
  RadialNodes radial_nodes(double lambda_nm, double r_max_px, double psi_abs) const;
  void pixel_kernel_symmetric(double lambda_nm, double psi, int half, std::vector<double>& out,
                              std::vector<double>* d_out) const;
  void pixel_kernel_mft(double lambda_nm, double psi, int half, std::vector<double>& out,
                        std::vector<double>* d_out) const;
  double zernike_phase_ref(double rho, double theta) const;

  CameraConfig cfg_;
  std::vector<std::vector<SpectralSample>> spectra_;
  std::vector<double> edges_;  // 0, ring radii, 1 (unique, sorted)
  std::vector<double> gl_x_, gl_w_;  // pixel quadrature nodes on [-0.5, 0.5], weights sum to 1
  int q_ = 1;
  bool symmetric_ = true;
  bool force_mft_ = false;
};

// Gauss-Legendre nodes and weights on [-1, 1].
void gauss_legendre(int n, std::vector<double>& x, std::vector<double>& w);
// Refractive index of soda-lime glass (Rubin 1985 fit, lambda in nm).
double soda_lime_index(double lambda_nm);
// Fringe/Wyant Zernike polynomial of Table 1, index 0..8.
double zernike(int index, double rho, double theta);
// Diffraction-limited OTF of a clear circular pupil (Eq. 15) at f / f_c = nu in [0, 1].
double diffraction_limited_mtf(double nu);

}  // namespace phasebench::simulate
