#include "phasebench/simulate/psf_basis.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <exception>

#include "phasebench/core/error.h"
#include "phasebench/core/parallel.h"
#include "phasebench/simulate/imaging.h"
#include "catmull_rom.h"
#include "fft.h"

namespace phasebench::simulate {

double kernel_l1_distance(const Kernel& k, const std::vector<double>& square, int S) {
  const int o = (S - k.size) / 2;
  double d = 0;
  for (int y = 0; y < S; ++y)
    for (int x = 0; x < S; ++x) {
      const int kx = x - o, ky = y - o;
      const double h = kx >= 0 && ky >= 0 && kx < k.size && ky < k.size ? k.at(kx, ky) : 0.0;
      d += std::fabs(h - square[std::size_t(y) * S + x]);
    }
  return d;
}

PsfBasis::PsfBasis(PsfCache& psfs, double tolerance) : optics_(psfs.optics()), tolerance_(tolerance) {
  if (!(tolerance > 0) || tolerance > 0.5)
    throw UsageError("psf_basis_tolerance: expected a number in (0, 0.5], got " + std::to_string(tolerance));
  const CameraConfig& cfg = optics_.config();
  bins_ = cfg.psi_count();
  std::vector<int> all(static_cast<std::size_t>(bins_));
  for (int b = 0; b < bins_; ++b) all[std::size_t(b)] = b;
  psfs.prepare(all);
  for (int b : all) size_ = std::max(size_, 2 * psfs.radius(b) + 1);
  const int S = size_, nc = optics_.channel_count();
  rank_.assign(std::size_t(nc), 0);
  bound_.assign(std::size_t(nc), 0.0);
  components_.resize(std::size_t(nc));
  coeff_.resize(std::size_t(nc));
  continuous_.assign(std::size_t(nc), -1.0);
  const BlasSingleThread one_blas_thread;  // the same bytes at any thread count
  for (int c = 0; c < nc; ++c) {
    Eigen::MatrixXd M = Eigen::MatrixXd::Zero(bins_, Eigen::Index(S) * S);
    for (int b = 0; b < bins_; ++b) {
      const Kernel& k = psfs.kernels(b)[std::size_t(c)];
      const int o = (S - k.size) / 2;
      for (int y = 0; y < k.size; ++y)
        for (int x = 0; x < k.size; ++x) M(b, Eigen::Index(y + o) * S + (x + o)) = k.at(x, y);
    }
    const Eigen::BDCSVD<Eigen::MatrixXd> svd(M, Eigen::ComputeThinV);
    const Eigen::MatrixXd& V = svd.matrixV();
    // The smallest rank whose every bin meets the tolerance, the residual updated one component at a time.
    Eigen::MatrixXd R = M;
    int K = 0;
    double worst = 0;
    for (int b = 0; b < bins_; ++b) worst = std::max(worst, R.row(b).lpNorm<1>());
    while (worst > tolerance && K < V.cols()) {
      const Eigen::VectorXd v = V.col(K);
      R -= (R * v) * v.transpose();
      ++K;
      worst = 0;
      for (int b = 0; b < bins_; ++b) worst = std::max(worst, R.row(b).lpNorm<1>());
    }
    if (worst > tolerance)
      throw Error("PSF basis: channel " + std::to_string(c) + " misses the tolerance at full rank");
    rank_[std::size_t(c)] = K;
    bound_[std::size_t(c)] = worst;
    const Eigen::MatrixXd A = M * V.leftCols(K);  // bins x K
    coeff_[std::size_t(c)].resize(std::size_t(bins_) * K);
    for (int b = 0; b < bins_; ++b)
      for (int k = 0; k < K; ++k) coeff_[std::size_t(c)][std::size_t(b) * K + k] = A(b, k);
    components_[std::size_t(c)].resize(std::size_t(K));
    for (int k = 0; k < K; ++k) components_[std::size_t(c)][std::size_t(k)].assign(V.col(k).data(), V.col(k).data() + V.rows());
  }
}

void PsfBasis::coefficients_at(int c, double psi, double* out) const {
  const CameraConfig& cfg = optics_.config();
  const int K = rank(c);
  const double t = std::clamp((psi - cfg.psi_min) / cfg.psi_step, 0.0, double(bins_ - 1));
  const int i = std::min(int(std::floor(t)), bins_ - 2 < 0 ? 0 : bins_ - 2);
  if (bins_ == 1) {
    std::copy_n(coefficients(c, 0), K, out);
    return;
  }
  const double u = t - i;
  // Catmull-Rom weights of samples i-1 .. i+2; at the range ends the missing sample is extrapolated
  // linearly (p[-1] = 2 p[0] - p[1]), which keeps the interpolation exact for linear data.
  double w[4];
  catmull_rom_weights(u, w);
  const double* p1 = coefficients(c, i);
  const double* p2 = coefficients(c, i + 1);
  const double* p0 = i > 0 ? coefficients(c, i - 1) : nullptr;
  const double* p3 = i + 2 < bins_ ? coefficients(c, i + 2) : nullptr;
  for (int k = 0; k < K; ++k) {
    const double a0 = p0 ? p0[k] : 2 * p1[k] - p2[k], a3 = p3 ? p3[k] : 2 * p2[k] - p1[k];
    out[k] = w[0] * a0 + w[1] * p1[k] + w[2] * p2[k] + w[3] * a3;
  }
}

std::vector<double> PsfBasis::reconstruct(int c, const double* a) const {
  std::vector<double> h(std::size_t(size_) * size_, 0.0);
  for (int k = 0; k < rank(c); ++k) {
    const auto& B = component(c, k);
    for (std::size_t i = 0; i < h.size(); ++i) h[i] += a[k] * B[i];
  }
  return h;
}

double PsfBasis::continuous_error(int c) const {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (continuous_[std::size_t(c)] >= 0) return continuous_[std::size_t(c)];
  }
  const CameraConfig& cfg = optics_.config();
  const int n = std::max(0, bins_ - 1) * 3;
  std::vector<double> err(std::size_t(n), 0.0);
  std::exception_ptr fail;
#pragma omp parallel for schedule(dynamic)
  for (int i = 0; i < n; ++i) {
    try {
      const double psi = cfg.psi_at(i / 3) + 0.25 * (i % 3 + 1) * cfg.psi_step;
      std::vector<double> a(std::size_t(rank(c)));
      coefficients_at(c, psi, a.data());
      err[std::size_t(i)] = kernel_l1_distance(optics_.channel_psf(c, psi), reconstruct(c, a.data()), size_);
    } catch (...) {
#pragma omp critical
      fail = std::current_exception();
    }
  }
  if (fail) std::rethrow_exception(fail);
  double worst = bound(c);
  for (double e : err) worst = std::max(worst, e);
  std::lock_guard<std::mutex> lock(mu_);
  continuous_[std::size_t(c)] = worst;
  return worst;
}

std::shared_ptr<const std::vector<std::complex<float>>> PsfBasis::spectrum(int c, int k, int nx, int ny) const {
  const auto key = std::make_tuple(c, k, nx, ny);
  {
    std::lock_guard<std::mutex> lock(mu_);
    auto it = spectra_.find(key);
    if (it != spectra_.end()) return it->second;
  }
  FftWorkspace ws(nx, ny);
  float* re = ws.real();
  std::fill(re, re + ws.real_size(), 0.0f);
  const int r = radius();
  const auto& B = component(c, k);
  for (int dy = -r; dy <= r; ++dy)
    for (int dx = -r; dx <= r; ++dx)
      re[std::size_t((dy + ny) % ny) * nx + std::size_t((dx + nx) % nx)] = float(B[std::size_t(dy + r) * size_ + std::size_t(dx + r)]);
  ws.forward(0);
  auto spec = std::make_shared<std::vector<std::complex<float>>>(ws.spectrum(0), ws.spectrum(0) + ws.spectrum_size());
  std::lock_guard<std::mutex> lock(mu_);
  // Spectra of one transform size at a time (one image size in a dataset build).
  for (auto it = spectra_.begin(); it != spectra_.end();)
    it = std::get<2>(it->first) != nx || std::get<3>(it->first) != ny ? spectra_.erase(it) : std::next(it);
  return spectra_.emplace(key, spec).first->second;
}

}  // namespace phasebench::simulate
