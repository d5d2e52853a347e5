#include "phasebench/methods/sparse/omp.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "phasebench/core/error.h"
#include "phasebench/core/parallel.h"

namespace phasebench::sparse {

Eigen::MatrixXd SparseCodes::dense(int atoms) const {
  Eigen::MatrixXd z = Eigen::MatrixXd::Zero(atoms, signals);
  for (int i = 0; i < signals; ++i)
    for (int j = 0; j < count[i]; ++j) z(atom[std::size_t(i) * stride + j], i) = coef[std::size_t(i) * stride + j];
  return z;
}

double SparseCodes::mean_count() const {
  double s = 0;
  for (int c : count) s += c;
  return signals ? s / signals : 0;
}

void normalise_columns(Eigen::MatrixXd& d) {
  for (Eigen::Index k = 0; k < d.cols(); ++k) {
    const double n = d.col(k).norm();
    if (!(n > 1e-300) || !std::isfinite(n))
      throw Error("dictionary atom " + std::to_string(k) + " has zero or non-finite norm");
    d.col(k) /= n;
  }
}

BatchOmp::BatchOmp(Eigen::MatrixXd dictionary) : d_(std::move(dictionary)) {
  if (d_.cols() == 0 || d_.rows() == 0) throw Error("BatchOmp: empty dictionary");
  for (Eigen::Index k = 0; k < d_.cols(); ++k) {
    const double n = d_.col(k).norm();
    if (!std::isfinite(n) || std::abs(n - 1) > 1e-6)
      throw Error("BatchOmp: atom " + std::to_string(k) + " has norm " + std::to_string(n) + ", expected 1");
  }
  dt_ = d_.transpose();
  g_.noalias() = dt_ * d_;  // Gram matrix, once (Eq. 27 precomputation)
}

namespace {
// One signal's pursuit over the Gram matrix. Work arrays are passed in to avoid allocation.
struct Workspace {
  Eigen::VectorXd alpha;
  Eigen::MatrixXd l;  // lower-triangular Cholesky factor of G_II, max_atoms x max_atoms
  std::vector<int> chosen;
  std::vector<const double*> columns;  // G's columns of the chosen atoms
  Eigen::VectorXd w, gamma, a0i;
};

// Portable 4-double vectors (GCC vector extensions): AVX registers in the AVX2 clone, SSE pairs in
// the default one, the same IEEE operations in both.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"
using v4d = double __attribute__((vector_size(32)));
using v4l = long long __attribute__((vector_size(32)));
inline v4d load4(const double* p) {
  v4d v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline void store4(double* p, const v4d& v) { std::memcpy(p, &v, sizeof v); }

// alpha = alpha0 - sum_j gamma_j G[:, chosen_j] in one pass over the K atoms (the n columns are read
// together, the sums stay in registers: n passes over a K-long beta cost twice as much). Each element
// is the same multiplies and adds, in the same order, as Eigen's beta = g0 * c0; beta += g1 * c1 ...;
// alpha = alpha0 - beta. Cloned for AVX2 without FMA, so the bytes do not depend on the CPU.
__attribute__((target_clones("avx2", "default"))) void update_correlations(const double* __restrict a0,
                                                                          const double* const* columns,
                                                                          const double* __restrict gamma, int n,
                                                                          double* __restrict alpha, int k_atoms) {
  int k = 0;
  for (; k + 8 <= k_atoms; k += 8) {
    v4d b0 = gamma[0] * load4(columns[0] + k), b1 = gamma[0] * load4(columns[0] + k + 4);
    for (int j = 1; j < n; ++j) {
      const double gj = gamma[j];
      b0 += gj * load4(columns[j] + k);
      b1 += gj * load4(columns[j] + k + 4);
    }
    store4(alpha + k, load4(a0 + k) - b0);
    store4(alpha + k + 4, load4(a0 + k + 4) - b1);
  }
  for (; k < k_atoms; ++k) {
    double b = gamma[0] * columns[0][k];
    for (int j = 1; j < n; ++j) b += gamma[j] * columns[j][k];
    alpha[k] = a0[k] - b;
  }
}

// The first index of the largest |alpha| > 0, or -1 (none); its value in `amax`. Each of 8 lanes
// keeps its own first maximum (strict >), then the lanes are merged, the lowest index winning a tie:
// the same atom as one scalar loop with a strict `>` (NaN never wins, as there).
__attribute__((target_clones("avx2", "default"))) int first_abs_max(const double* __restrict alpha, int k_atoms,
                                                                   double& amax) {
  const v4l sign_off = {0x7fffffffffffffffLL, 0x7fffffffffffffffLL, 0x7fffffffffffffffLL, 0x7fffffffffffffffLL};
  v4d m0 = {0, 0, 0, 0}, m1 = m0;
  v4l i0 = {-1, -1, -1, -1}, i1 = i0, k0 = {0, 1, 2, 3}, k1 = {4, 5, 6, 7};
  const v4l step = {8, 8, 8, 8};
  int k = 0;
  for (; k + 8 <= k_atoms; k += 8) {
    const v4d a0 = (v4d)((v4l)load4(alpha + k) & sign_off), a1 = (v4d)((v4l)load4(alpha + k + 4) & sign_off);
    const v4l g0 = a0 > m0, g1 = a1 > m1;
    m0 = g0 ? a0 : m0;
    i0 = g0 ? k0 : i0;
    m1 = g1 ? a1 : m1;
    i1 = g1 ? k1 : i1;
    k0 += step;
    k1 += step;
  }
  double best = 0;
  long long at = -1;
  for (int t = 0; t < 8; ++t) {
    const double v = t < 4 ? m0[t] : m1[t - 4];
    const long long i = t < 4 ? i0[t] : i1[t - 4];
    if (v > best || (v == best && v > 0 && i < at)) best = v, at = i;
  }
  for (; k < k_atoms; ++k) {  // the tail's indices follow every lane's
    const double v = std::abs(alpha[k]);
    if (v > best) best = v, at = k;
  }
  amax = best;
  return int(at);
}
#pragma GCC diagnostic pop

void pursue(const Eigen::MatrixXd& g, const double* alpha0, double x_norm_sq, const OmpOptions& opt, Workspace& ws,
            std::int32_t* out_atom, double* out_coef, std::int32_t& out_count, double& out_residual) {
  const int k_atoms = static_cast<int>(g.rows());
  const int lmax = std::min(opt.max_atoms, k_atoms);
  out_count = 0;
  out_residual = x_norm_sq;
  if (!(x_norm_sq > 0) || !std::isfinite(x_norm_sq) || x_norm_sq <= opt.target_error_sq || lmax <= 0) return;
  Eigen::Map<const Eigen::VectorXd> a0(alpha0, k_atoms);
  ws.chosen.clear();
  ws.columns.clear();
  int n = 0;
  double residual = x_norm_sq;
  while (n < lmax) {
    // The chosen atoms' correlations are zeroed (exactly zero in exact arithmetic, round-off here),
    // so the argmax skips them without a per-atom flag.
    double amax = 0;
    const int best = first_abs_max(n == 0 ? alpha0 : ws.alpha.data(), k_atoms, amax);
    // Nothing left correlates with the residual (a flat patch, or a residual at round-off level).
    if (best < 0 || amax * amax <= 1e-28 * x_norm_sq) break;
    if (n > 0) {
      // w = L^-1 G_{I,best}; new pivot = 1 - w^T w (Rubinstein et al. 2008, Alg. 2).
      for (int j = 0; j < n; ++j) ws.w[j] = g(ws.chosen[j], best);
      ws.l.topLeftCorner(n, n).triangularView<Eigen::Lower>().solveInPlace(ws.w.head(n));
      const double pivot = 1.0 - ws.w.head(n).squaredNorm();
      if (pivot <= opt.pivot_tolerance) break;  // the atom is (numerically) in the span of the chosen ones
      ws.l.row(n).head(n) = ws.w.head(n).transpose();
      ws.l(n, n) = std::sqrt(pivot);
    } else {
      ws.l(0, 0) = 1.0;
    }
    ws.chosen.push_back(best);
    ws.columns.push_back(g.col(best).data());
    ++n;
    // gamma_I = (L L^T)^-1 alpha0_I
    for (int j = 0; j < n; ++j) ws.a0i[j] = a0[ws.chosen[j]];
    ws.gamma.head(n) = ws.a0i.head(n);
    auto lv = ws.l.topLeftCorner(n, n).triangularView<Eigen::Lower>();
    lv.solveInPlace(ws.gamma.head(n));
    lv.transpose().solveInPlace(ws.gamma.head(n));
    // alpha = alpha0 - G_I gamma_I
    update_correlations(a0.data(), ws.columns.data(), ws.gamma.data(), n, ws.alpha.data(), k_atoms);
    for (int j = 0; j < n; ++j) ws.alpha[ws.chosen[j]] = 0.0;
    // ||x - D_I gamma||^2 = ||x||^2 - gamma^T alpha0_I, since G_II gamma = alpha0_I.
    residual = std::max(0.0, x_norm_sq - ws.gamma.head(n).dot(ws.a0i.head(n)));
    if (residual <= opt.target_error_sq) break;
  }
  out_count = n;
  for (int j = 0; j < n; ++j) {
    out_atom[j] = ws.chosen[j];
    out_coef[j] = ws.gamma[j];
  }
  out_residual = n > 0 ? residual : x_norm_sq;
}
}  // namespace

SparseCodes BatchOmp::encode(const Eigen::MatrixXd& x, const OmpOptions& opt) const {
  if (x.rows() != d_.rows())
    throw Error("BatchOmp: signals have " + std::to_string(x.rows()) + " rows, the dictionary " +
                std::to_string(d_.rows()));
  if (opt.max_atoms < 0) throw UsageError("omp: max_atoms must be >= 0");
  SparseCodes out;
  out.signals = static_cast<int>(x.cols());
  out.stride = std::max(0, std::min(opt.max_atoms, atoms()));
  out.count.assign(out.signals, 0);
  out.atom.assign(std::size_t(out.signals) * out.stride, -1);
  out.coef.assign(std::size_t(out.signals) * out.stride, 0.0);
  out.residual_sq.assign(out.signals, 0.0);
  const int k_atoms = atoms();
  const int lmax = std::max(1, out.stride);
  // The OpenMP threads share the work out themselves: OpenBLAS's own pool on the same cores would
  // fight them (a Kodak restore on 2 threads ran slower than on 1: 534 against 376 ms).
  const BlasSingleThread one_blas_thread;
  // Each task takes a block of signals through D^T X (one single-threaded BLAS product) and straight
  // on through their pursuits, so the K x block correlations stay in cache (2.4 MB at K = 1152): computed as a
  // frame-wide product first they were written to memory, zeroed by Eigen before the product, and
  // read back by the pursuit (3 passes over ~0.9 GB for a 12-px Kodak restore). Not much smaller:
  // each product repacks the whole dictionary (64-signal blocks ran 4 % slower end to end). A column's
  // dot products do not depend on the block it falls in, so the codes are the same at any thread count.
  const Eigen::Index block = 256, blocks = (x.cols() + block - 1) / block;
#pragma omp parallel if (blocks > 1 && !omp_in_parallel())
  {
    Workspace ws;
    ws.alpha.resize(k_atoms);
    ws.l = Eigen::MatrixXd::Zero(lmax, lmax);
    ws.chosen.reserve(lmax);
    ws.columns.reserve(lmax);
    ws.w.resize(lmax);
    ws.gamma.resize(lmax);
    ws.a0i.resize(lmax);
    Eigen::MatrixXd dtx(k_atoms, std::min(block, x.cols()));  // reused from block to block
#pragma omp for schedule(dynamic, 1)
    for (Eigen::Index b = 0; b < blocks; ++b) {
      const Eigen::Index c0 = b * block, w = std::min(block, x.cols() - c0);
      auto corr = dtx.leftCols(w);
      corr.noalias() = dt_ * x.middleCols(c0, w);
      for (Eigen::Index j = 0; j < w; ++j) {
        const int i = static_cast<int>(c0 + j);
        const std::size_t o = std::size_t(i) * out.stride;
        pursue(g_, corr.col(j).data(), x.col(c0 + j).squaredNorm(), opt, ws, out.atom.data() + o,
               out.coef.data() + o, out.count[i], out.residual_sq[i]);
      }
    }
  }
  return out;
}

PlainOmpResult plain_omp(const Eigen::MatrixXd& d, const Eigen::VectorXd& x, const OmpOptions& opt) {
  PlainOmpResult r;
  const double xn = x.squaredNorm();
  r.residual_sq = xn;
  if (!(xn > 0) || xn <= opt.target_error_sq) return r;
  const int lmax = std::min<int>(opt.max_atoms, static_cast<int>(d.cols()));
  Eigen::VectorXd res = x;
  Eigen::MatrixXd q(d.rows(), 0);  // orthonormal basis of the chosen atoms (for the dependence test)
  std::vector<char> used(d.cols(), 0);
  while (static_cast<int>(r.atoms.size()) < lmax) {
    const Eigen::VectorXd c = d.transpose() * res;  // Fig. 19: correlations with the residual
    int best = -1;
    double amax = 0;
    for (int k = 0; k < c.size(); ++k)
      if (!used[k] && std::abs(c[k]) > amax) {
        amax = std::abs(c[k]);
        best = k;
      }
    if (best < 0 || amax * amax <= 1e-28 * xn) break;
    Eigen::VectorXd v = d.col(best);
    if (q.cols() > 0) {
      const Eigen::VectorXd p = q.transpose() * v;
      if (1.0 - p.squaredNorm() <= opt.pivot_tolerance) break;
      v -= q * p;
    }
    q.conservativeResize(Eigen::NoChange, q.cols() + 1);
    q.col(q.cols() - 1) = v.normalized();
    used[best] = 1;
    r.atoms.push_back(best);
    Eigen::MatrixXd di(d.rows(), r.atoms.size());
    for (std::size_t j = 0; j < r.atoms.size(); ++j) di.col(j) = d.col(r.atoms[j]);
    const Eigen::VectorXd z = di.colPivHouseholderQr().solve(x);  // least squares afresh
    res = x - di * z;
    r.coefs.assign(z.data(), z.data() + z.size());
    r.residual_sq = res.squaredNorm();
    if (r.residual_sq <= opt.target_error_sq) break;
  }
  return r;
}

}  // namespace phasebench::sparse
