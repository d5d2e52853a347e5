#include "phasebench/simulate/psfde.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "phasebench/core/error.h"

namespace phasebench::simulate {
namespace {
constexpr double kPi = 3.14159265358979323846;
using cd = std::complex<double>;

std::vector<double> radii_of(const PsfdeGrid& g) {
  if (!(g.dr_px > 0) || !(g.r_max_px > g.dr_px)) throw Error("PSFDE grid: need 0 < dr_px < r_max_px");
  const int n = int(std::floor(g.r_max_px / g.dr_px + 1e-9));
  std::vector<double> r(n + 1);
  for (int i = 0; i <= n; ++i) r[i] = i * g.dr_px;
  return r;
}

void check_symmetric(const Optics& o) {
  if (!o.radially_symmetric())
    throw UsageError("PSFDE and the mask search need a radially symmetric pupil (Zernike 0, 3, 8 only)");
}
}  // namespace

double radial_energy(const std::vector<double>& f, double dr) {
  // 2 pi int f(r)^2 r dr on r_i = i dr: the trapezoid rule plus the Euler-Maclaurin end correction
  // at r = 0, where g(r) = r f^2 has g'(0) = f(0)^2 (so the error is O(dr^4), not O(dr^2)); at
  // r_max the integrand has decayed.
  double s = 0;
  for (std::size_t i = 1; i < f.size(); ++i) s += (i + 1 == f.size() ? 0.5 : 1.0) * f[i] * f[i] * double(i) * dr;
  s = s * dr + dr * dr / 12.0 * f[0] * f[0];
  return 2 * kPi * s;
}

void radial_psf_and_derivative(const Optics& o, double lambda_nm, double psi, const PsfdeGrid& g, std::vector<double>& h,
                               std::vector<double>& dh) {
  check_symmetric(o);
  const auto r = radii_of(g);
  std::vector<cd> a, da;
  o.radial_field(lambda_nm, psi, r, a, &da);
  const double s = o.length_scale_px(lambda_nm), norm = 1.0 / (kPi * s * s);
  h.resize(r.size());
  dh.resize(r.size());
  for (std::size_t i = 0; i < r.size(); ++i) {
    h[i] = std::norm(a[i]) * norm;
    dh[i] = 2 * std::real(std::conj(a[i]) * da[i]) * norm;  // Eq. 44-46
  }
}

double psfde(const Optics& o, int channel, double psi, const PsfdeGrid& g) {
  // A polychromatic channel's derivative is the weighted sum of its wavelengths' derivatives.
  std::vector<double> h, dh, sum;
  for (const auto& sample : o.spectrum(channel)) {
    radial_psf_and_derivative(o, sample.wavelength_nm, psi, g, h, dh);
    if (sum.empty()) sum.assign(dh.size(), 0.0);
    for (std::size_t i = 0; i < dh.size(); ++i) sum[i] += sample.weight * dh[i];
  }
  return radial_energy(sum, g.dr_px);  // Eq. 47
}

double joint_psfde(const Optics& o, double psi, const PsfdeGrid& g) {
  double s = 0;
  for (int c = 0; c < o.channel_count(); ++c) s += psfde(o, c, psi, g);  // Eq. 48
  return s;
}

std::vector<double> joint_psfde_curve(const Optics& o, const std::vector<double>& psis, const PsfdeGrid& g) {
  std::vector<double> out(psis.size());
#pragma omp parallel for schedule(dynamic)
  for (int i = 0; i < int(psis.size()); ++i) out[i] = joint_psfde(o, psis[i], g);
  return out;
}

double depth_diversity_merit(const std::vector<double>& c) {
  if (c.empty()) throw Error("depth_diversity_merit: empty curve");
  return *std::min_element(c.begin(), c.end());
}

double compensation_merit(const std::vector<double>& c, const std::vector<double>& ref) {
  if (c.size() != ref.size() || c.empty()) throw Error("compensation_merit: curves differ in length");
  double num = 0, den = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    num += (c[i] - ref[i]) * (c[i] - ref[i]);
    den += ref[i] * ref[i];
  }
  return -num / den;
}

// ---------------------------------------------------------------- mask search

std::vector<MaskCandidate> enumerate_masks(const MaskSearchOptions& opt) {
  if (opt.rings < 1 || opt.rings > 4) throw UsageError("mask search: --rings must be 1...4");
  if (!(opt.radius_step > 0 && opt.radius_step <= 0.5)) throw UsageError("mask search: --radius-step must be in (0, 0.5]");
  if (!(opt.phase_max > 0 && opt.phase_max <= 1000)) throw UsageError("mask search: --phase-max must be in (0, 1000] rad");
  if (!(opt.phase_step > 0 && opt.phase_step <= opt.phase_max))
    throw UsageError("mask search: --phase-step must be positive and at most --phase-max");
  if (opt.phase_max / opt.phase_step > 1000) throw UsageError("mask search: --phase-max / --phase-step gives more than 1000 phases");
  const int G = int(std::llround(1.0 / opt.radius_step));
  if (std::fabs(G * opt.radius_step - 1.0) > 1e-9) throw UsageError("mask search: 1 / --radius-step must be an integer");
  std::vector<double> phases;
  for (int k = 1; k * opt.phase_step <= opt.phase_max + 1e-9; ++k) phases.push_back(k * opt.phase_step);
  const int E = opt.rings + 1;
  std::vector<MaskCandidate> out;
  std::vector<int> idx(E);
  std::function<void(int, int)> edges = [&](int pos, int from) {
    if (pos == E) {
      std::vector<double> radii;
      for (int i : idx) radii.push_back(i / double(G));
      std::vector<int> ph(opt.rings, 0);
      while (true) {
        MaskCandidate m;
        m.radii = radii;
        for (int k = 0; k < opt.rings; ++k) m.phases.push_back(phases[ph[k]]);
        out.push_back(m);
        int k = opt.rings - 1;
        while (k >= 0 && ++ph[k] == int(phases.size())) ph[k--] = 0;
        if (k < 0) break;
      }
      return;
    }
    for (int i = from; i <= G; ++i) {
      idx[pos] = i;
      edges(pos + 1, i + 1);
    }
  };
  edges(0, 0);
  if (opt.max_candidates && out.size() > opt.max_candidates) out.resize(opt.max_candidates);
  return out;
}

namespace {
// The merit of a (possibly partial) curve: both merits only decrease as values are added.
double merit_of(const std::vector<double>& curve, const MaskSearchOptions& opt) {
  if (opt.reference_curve.empty()) return depth_diversity_merit(curve);
  double num = 0, den = 0;
  for (double r : opt.reference_curve) den += r * r;
  for (std::size_t i = 0; i < curve.size(); ++i) num += (curve[i] - opt.reference_curve[i]) * (curve[i] - opt.reference_curve[i]);
  return -num / den;
}
}  // namespace

double mask_merit_brute(const CameraConfig& base, const MaskCandidate& m, const MaskSearchOptions& opt) {
  CameraConfig c = base;
  c.mask.radii = m.radii;
  c.mask.phases_rad = m.phases;
  Optics o(c);
  check_symmetric(o);
  std::vector<double> curve;
  for (double psi : opt.psis) curve.push_back(joint_psfde(o, psi, opt.grid));
  return merit_of(curve, opt);
}

FastMaskEvaluator::FastMaskEvaluator(const CameraConfig& base, const MaskSearchOptions& opt)
    : base_(base), opt_(opt) {
  base_.mask = RingMask{};
  Optics o(base_);
  check_symmetric(o);
  if (opt.psis.empty()) throw UsageError("mask search: no Psi values to evaluate");
  if (!opt.reference_curve.empty() && opt.reference_curve.size() != opt.psis.size())
    throw UsageError("mask search: the reference curve needs one value per Psi");
  const int G = int(std::llround(1.0 / opt.radius_step));
  for (int i = 0; i <= G; ++i) grid_.push_back(i / double(G));
  const auto r = radii_of(opt.grid);
  nr_ = int(r.size());
  double psi_abs = std::max(std::fabs(base_.psi_min), std::fabs(base_.psi_max));
  for (double p : opt.psis) psi_abs = std::max(psi_abs, std::fabs(p));
  const int C = o.channel_count();
  for (int c = 0; c < C; ++c) {
    if (o.spectrum(c).size() != 1) throw UsageError("fast mask search: polychromatic channels are not supported; use brute force");
    mask_scale_.push_back(o.mask_phase_scale(o.spectrum(c)[0].wavelength_nm));
  }
  f_.assign(opt.psis.size() * C, {});
  df_.assign(opt.psis.size() * C, {});
  std::vector<double> x, w;
  // Per channel: Gauss-Legendre nodes of each elementary annulus and the Hankel kernel values
  // J0 at (r_i, rho_j), shared by every Psi (the F_mn precomputation of Eq. 69-73).
  for (int c = 0; c < C; ++c) {
    const double lam = o.spectrum(c)[0].wavelength_nm, s = o.length_scale_px(lam), sc = o.psi_scale(lam);
    const double omega = o.hankel_phase_rate(lam, opt.grid.r_max_px, psi_abs);
    std::vector<std::vector<double>> rho(G), wt(G);
    std::vector<std::vector<double>> J(G);
    for (int e = 0; e < G; ++e) {
      const double a = grid_[e], b = grid_[e + 1], L = b - a;
      const int cnt = int(std::ceil(omega * L * 0.5)) + 16;
      gauss_legendre(cnt, x, w);
      for (int i = 0; i < cnt; ++i) {
        rho[e].push_back(a + 0.5 * L * (x[i] + 1));
        wt[e].push_back(0.5 * L * w[i]);
      }
      J[e].resize(std::size_t(cnt) * nr_);
      for (int i = 0; i < nr_; ++i)
        for (int j = 0; j < cnt; ++j) J[e][std::size_t(i) * cnt + j] = ::j0(2 * kPi * r[i] * rho[e][j] / s);
    }
    for (std::size_t p = 0; p < opt.psis.size(); ++p) {
      auto& F = f_[p * C + c];
      auto& dF = df_[p * C + c];
      F.assign(G, std::vector<cd>(nr_));
      dF.assign(G, std::vector<cd>(nr_));
      for (int e = 0; e < G; ++e) {
        const int cnt = int(rho[e].size());
        std::vector<cd> q(cnt);
        for (int j = 0; j < cnt; ++j) {
          const double rr = rho[e][j];
          q[j] = 2 * kPi * rr * wt[e][j] * std::polar(1.0, sc * opt.psis[p] * rr * rr + o.pupil_phase(rr, 0, 0, lam));
        }
        for (int i = 0; i < nr_; ++i) {
          cd acc = 0, dacc = 0;
          const double* Ji = &J[e][std::size_t(i) * cnt];
          for (int j = 0; j < cnt; ++j) {
            const cd t = Ji[j] * q[j];
            acc += t;
            dacc += cd(0, sc * rho[e][j] * rho[e][j]) * t;
          }
          F[e][i] = acc;
          dF[e][i] = dacc;
        }
      }
    }
  }
}

std::vector<double> FastMaskEvaluator::joint_curve(const MaskCandidate& m, double stop_below) const {
  const int G = int(grid_.size()) - 1, C = int(mask_scale_.size());
  Optics o(base_);
  // Phase of each elementary annulus at the reference wavelength.
  std::vector<double> phase(G, 0.0);
  for (int e = 0; e < G; ++e) {
    const double mid = 0.5 * (grid_[e] + grid_[e + 1]);
    for (std::size_t k = 0; k + 1 < m.radii.size(); ++k)
      if (mid > m.radii[k] && mid < m.radii[k + 1]) phase[e] = m.phases[k];
  }
  std::vector<double> curve;
  std::vector<cd> a(nr_), da(nr_);
  std::vector<double> dh(nr_);
  for (std::size_t p = 0; p < opt_.psis.size(); ++p) {
    double joint = 0;
    for (int c = 0; c < C; ++c) {
      const double lam = o.spectrum(c)[0].wavelength_nm, s = o.length_scale_px(lam), norm = 1.0 / (kPi * s * s);
      std::fill(a.begin(), a.end(), 0.0);
      std::fill(da.begin(), da.end(), 0.0);
      const auto& F = f_[p * C + c];
      const auto& dF = df_[p * C + c];
      for (int e = 0; e < G; ++e) {
        const cd w = std::polar(1.0, mask_scale_[c] * phase[e]);
        for (int i = 0; i < nr_; ++i) {
          a[i] += w * F[e][i];
          da[i] += w * dF[e][i];
        }
      }
      for (int i = 0; i < nr_; ++i) dh[i] = 2 * std::real(std::conj(a[i]) * da[i]) * norm;
      joint += radial_energy(dh, opt_.grid.dr_px);
    }
    curve.push_back(joint);
    if (merit_of(curve, opt_) < stop_below) break;
  }
  return curve;
}

double FastMaskEvaluator::merit(const MaskCandidate& m) const { return merit_of(joint_curve(m), opt_); }

MaskSearchResult search_masks(const CameraConfig& base, const MaskSearchOptions& opt, bool fast,
                              const std::function<void(std::size_t)>& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  const auto cands = enumerate_masks(opt);
  if (cands.empty()) throw UsageError("mask search: no candidate masks for these options");
  std::unique_ptr<FastMaskEvaluator> ev;
  if (fast) ev = std::make_unique<FastMaskEvaluator>(base, opt);
  std::vector<double> merits(cands.size(), -std::numeric_limits<double>::infinity());
  std::vector<char> pruned(cands.size(), 0);
  double best_so_far = opt.reference_curve.empty() ? opt.benchmark_merit : -INFINITY;
#pragma omp parallel for schedule(dynamic, 4)
  for (long long i = 0; i < (long long)cands.size(); ++i) {
    double thr;
#pragma omp critical(mask_best)
    thr = best_so_far;
    double m;
    if (fast) {
      // The merit is a minimum over Psi: a partial minimum below the bar already loses (exact pruning).
      auto curve = ev->joint_curve(cands[i], opt.prune ? thr : -INFINITY);
      m = merit_of(curve, opt);
      if (curve.size() < opt.psis.size()) pruned[i] = 1;
    } else {
      m = mask_merit_brute(base, cands[i], opt);
    }
    merits[i] = m;
    if (!pruned[i]) {
#pragma omp critical(mask_best)
      best_so_far = std::max(best_so_far, m);
    }
    if (progress) progress(1);
  }
  MaskSearchResult r;
  r.best_merit = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < cands.size(); ++i) {
    if (pruned[i]) {
      ++r.pruned;
      continue;
    }
    ++r.evaluated;
    if (merits[i] > r.best_merit) {  // ties: the lowest index, whatever the thread count
      r.best_merit = merits[i];
      r.best = cands[i];
    }
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace phasebench::simulate
