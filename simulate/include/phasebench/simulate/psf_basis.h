#pragma once
// A low-rank basis of a camera's PSF family across Psi (issue 19), per channel:
//   h_c(Psi_b) ~= sum_{k<K_c} a_{c,k}(b) B_{c,k},
// the B_{c,k} orthonormal (the right singular vectors of the matrix whose rows are the kernels of
// every bin of the Psi grid, embedded in one S x S square). Then the linear model is K_c
// convolutions of the image weighted per pixel by a_{c,k}(Psi(x)), whatever the number of bins a
// depth map occupies.
//
// Error bound: K_c is the smallest rank for which every bin's kernel error ||h_b - sum_k a_k B_k||_1
// is at most the tolerance; then |out_lowrank - out_exact| <= bound_c * max|I| at every pixel (plus
// float rounding). The family is close to low rank (defocus is smooth in Psi): thesis-kowa needs
// 32 components over its three channels for 1e-4 (24 for 1e-3, 45 for 1e-6).
//
// Continuous Psi: a_{c,k}(Psi) between the grid's samples by Catmull-Rom cubic interpolation, so
// pixels are imaged at their unquantised Psi (the kernel channel_psf(c, Psi) would give). Its bound,
// continuous_error(), is measured against exact PSFs at every interval's midpoint and quarter points.
#include <complex>
#include <map>
#include <memory>
#include <mutex>
#include <tuple>
#include <vector>

#include "phasebench/simulate/optics.h"

namespace phasebench::simulate {

class PsfCache;

class PsfBasis {
 public:
  // Computes the kernels of every bin (through the cache) and the truncated SVD per channel.
  PsfBasis(PsfCache& psfs, double tolerance);

  const Optics& optics() const { return optics_; }
  double tolerance() const { return tolerance_; }
  int channels() const { return int(rank_.size()); }
  int size() const { return size_; }        // S: components are S x S, S odd
  int radius() const { return size_ / 2; }
  int rank(int c) const { return rank_[std::size_t(c)]; }
  // The largest L1 kernel error over the grid's bins with the chosen rank (<= tolerance).
  double bound(int c) const { return bound_[std::size_t(c)]; }
  // Component k of channel c, row-major S x S.
  const std::vector<double>& component(int c, int k) const { return components_[std::size_t(c)][std::size_t(k)]; }
  // a_{c,k}(bin), k < rank(c).
  const double* coefficients(int c, int bin) const {
    return coeff_[std::size_t(c)].data() + std::size_t(bin) * std::size_t(rank_[std::size_t(c)]);
  }
  // a_{c,k}(Psi) for any Psi (clamped to the grid's range): Catmull-Rom between the grid's samples.
  void coefficients_at(int c, double psi, double* out) const;
  // The kernel the basis gives channel c at a bin or at a continuous Psi (S x S, row-major).
  std::vector<double> reconstruct(int c, const double* coefficients) const;
  // max over Psi of ||channel_psf(c, Psi) - reconstruction||_1, sampled at the midpoint and quarter
  // points of every grid interval (computed on first call: 3 PSFs per interval and channel).
  double continuous_error(int c) const;

  // r2c spectrum (ny x (nx/2+1)) of component k of channel c centred at the origin; cached.
  std::shared_ptr<const std::vector<std::complex<float>>> spectrum(int c, int k, int nx, int ny) const;

 private:
  const Optics& optics_;
  double tolerance_;
  int size_ = 0, bins_ = 0;
  std::vector<int> rank_;
  std::vector<double> bound_;
  std::vector<std::vector<std::vector<double>>> components_;
  std::vector<std::vector<double>> coeff_;  // per channel: bins x rank
  mutable std::mutex mu_;
  mutable std::vector<double> continuous_;  // per channel, < 0 until measured
  mutable std::map<std::tuple<int, int, int, int>, std::shared_ptr<const std::vector<std::complex<float>>>> spectra_;
};

// The L1 distance between a kernel and an S x S row-major square (the kernel centred in it).
double kernel_l1_distance(const Kernel& k, const std::vector<double>& square, int S);

}  // namespace phasebench::simulate
