#include "phasebench/simulate/optics.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <numeric>

#include "phasebench/core/error.h"
#include "phasebench/core/json_fields.h"

namespace phasebench::simulate {
namespace {
constexpr double kPi = 3.14159265358979323846;
using cd = std::complex<double>;

// Catmull-Rom interpolation of f sampled at integer t >= 0, even about t = 0 (f[-k] = f[k]),
// clamped at the end, written as four taps so that psf_operator() can build the same map as a matrix.
void catmull_rom_taps(std::size_t n, double t, std::size_t idx[4], double w[4]) {
  long i = long(std::floor(t));
  const double u = t - double(i);
  for (int k = 0; k < 4; ++k) {
    long j = std::labs(i - 1 + k);
    if (j >= long(n)) j = long(n) - 1;
    idx[k] = std::size_t(j);
  }
  w[0] = 0.5 * (-u + 2 * u * u - u * u * u);
  w[1] = 1 - 2.5 * u * u + 1.5 * u * u * u;
  w[2] = 0.5 * (u + 4 * u * u - 3 * u * u * u);
  w[3] = 0.5 * (-u * u + u * u * u);
}

// The same interpolation in Horner form, the PSF's hot loop (15 % fewer instructions than going
// through the taps; the optics-layer test checks the two agree to 1e-12 on whole kernels).
double catmull_rom(const std::vector<double>& f, double t) {
  long i = long(std::floor(t));
  double u = t - double(i);
  auto at = [&](long k) {
    k = std::labs(k);
    if (k >= long(f.size())) k = long(f.size()) - 1;
    return f[std::size_t(k)];
  };
  double p0 = at(i - 1), p1 = at(i), p2 = at(i + 1), p3 = at(i + 2);
  return p1 + 0.5 * u * (p2 - p0 + u * (2 * p0 - 5 * p1 + 4 * p2 - p3 + u * (3 * (p1 - p2) + p3 - p0)));
}

// Radial sampling of the intensity before pixel integration: step and count for a kernel half-size.
double radial_step_px(double fc) { return std::min(1.0 / 32, 0.04 / fc); }

// K[i, j] = 2 pi rho_j w_j J0(2 pi rho_j r_i / s) at r_i = i dr: field(r_i) = sum_j K[i, j] P(rho_j).
Eigen::MatrixXd hankel_matrix(const std::vector<double>& rho, const std::vector<double>& weight, double s, double dr,
                              int nr) {
  const int nj = int(rho.size());
  Eigen::MatrixXd K(nr, nj);
  for (int j = 0; j < nj; ++j) {
    const double c = 2 * kPi * rho[j] * weight[j], k = 2 * kPi * rho[j] / s;
    for (int i = 0; i < nr; ++i) K(i, j) = c * ::j0(k * i * dr);
  }
  return K;
}

// Hankel kernel table for one wavelength and kernel half-size: field(r_i) = sum_j K[i,j] P(rho_j).
struct HankelTable {
  double dr;
  std::vector<double> rho, weight;
  Eigen::MatrixXd K;  // n_r x n_rho
};

// Keyed by the exact bytes of everything a table holds: wavelength, length scale, half size and
// the radial nodes (which follow the ring edges, so two masks never share a table).
struct TableCache {
  std::mutex mu;
  std::map<std::string, std::shared_ptr<const HankelTable>> tables;
};
}  // namespace

double Kernel::sum() const { return std::accumulate(v.begin(), v.end(), 0.0); }

void gauss_legendre(int n, std::vector<double>& x, std::vector<double>& w) {
  x.assign(n, 0);
  w.assign(n, 0);
  for (int i = 0; i < (n + 1) / 2; ++i) {
    double z = std::cos(kPi * (i + 0.75) / (n + 0.5)), pp = 0;
    for (int it = 0; it < 100; ++it) {
      double p1 = 1, p2 = 0;
      for (int j = 1; j <= n; ++j) {
        double p3 = p2;
        p2 = p1;
        p1 = ((2.0 * j - 1) * z * p2 - (j - 1.0) * p3) / j;
      }
      pp = n * (z * p1 - p2) / (z * z - 1);
      double z1 = z;
      z = z1 - p1 / pp;
      if (std::fabs(z - z1) < 1e-15) break;
    }
    x[i] = -z;
    x[n - 1 - i] = z;
    w[i] = w[n - 1 - i] = 2 / ((1 - z * z) * pp * pp);
  }
}

double soda_lime_index(double lambda_nm) {
  // M. Rubin, "Optical properties of soda lime silica glasses", Solar Energy Materials 12 (1985)
  // 275-288; the dispersion fit n = 1.5130 - 0.003169 l^2 + 0.003962 / l^2 (l in um, 0.31-4.6 um).
  double l = lambda_nm * 1e-3;
  return 1.5130 - 0.003169 * l * l + 0.003962 / (l * l);
}

double zernike(int idx, double r, double t) {
  switch (idx) {
    case 0: return 1;
    case 1: return r * std::cos(t);
    case 2: return r * std::sin(t);
    case 3: return 2 * r * r - 1;
    case 4: return r * r * std::cos(2 * t);
    case 5: return r * r * std::sin(2 * t);
    case 6: return (3 * r * r - 2) * r * std::cos(t);
    case 7: return (3 * r * r - 2) * r * std::sin(t);
    case 8: return 6 * r * r * r * r - 6 * r * r + 1;
  }
  throw Error("zernike: index " + std::to_string(idx) + " outside 0..8");
}

double diffraction_limited_mtf(double nu) {
  nu = std::fabs(nu);
  if (nu >= 1) return 0;
  return (2 / kPi) * (std::acos(nu) - nu * std::sqrt(1 - nu * nu));  // Eq. 15
}

Optics::Optics(CameraConfig cfg) : cfg_(std::move(cfg)) {
  if (cfg_.channels.empty()) throw ConfigError("wavelengths_nm: no channels");
  for (auto& ch : cfg_.channels) {
    std::vector<SpectralSample> s;
    if (ch.spectrum_nm.empty()) {
      s.push_back({ch.wavelength_nm, 1.0});
    } else {
      double sw = std::accumulate(ch.spectrum_weight.begin(), ch.spectrum_weight.end(), 0.0);
      for (std::size_t i = 0; i < ch.spectrum_nm.size(); ++i)
        if (ch.spectrum_weight[i] > 0) s.push_back({ch.spectrum_nm[i], ch.spectrum_weight[i] / sw});
    }
    spectra_.push_back(std::move(s));
  }
  edges_ = {0.0, 1.0};
  for (double r : cfg_.mask.radii) edges_.push_back(r);
  std::sort(edges_.begin(), edges_.end());
  edges_.erase(std::unique(edges_.begin(), edges_.end(), [](double a, double b) { return std::fabs(a - b) < 1e-12; }),
               edges_.end());
  for (auto& [k, v] : cfg_.zernike_rad)
    if (v != 0 && k != 0 && k != 3 && k != 8) symmetric_ = false;

  // Pixel quadrature: the intensity holds frequencies up to f_c; pick Q so that Gauss-Legendre's
  // error term (pi f_c)^(2Q) / (2Q)! stays below 1e-8.
  double fc = 0;
  for (auto& s : spectra_)
    for (auto& w : s) fc = std::max(fc, cutoff_cycles_per_px(w.wavelength_nm));
  if (cfg_.psf.pixel_integration) {
    q_ = 3;
    auto err = [&](int q) {
      double e = 1;
      for (int k = 1; k <= 2 * q; ++k) e *= kPi * fc / k;
      return e;
    };
    while (err(q_) > 1e-8 && q_ < 24) ++q_;
    gauss_legendre(q_, gl_x_, gl_w_);
    for (auto& x : gl_x_) x *= 0.5;
    for (auto& w : gl_w_) w *= 0.5;
  } else {
    q_ = 1;
    gl_x_ = {0.0};
    gl_w_ = {1.0};
  }
}

double Optics::psi_infinity() const { return psi_from_depth(std::numeric_limits<double>::infinity()); }

double Optics::psi_from_depth(double z) const {
  if (std::isnan(z) || z <= 0) throw Error("psi_from_depth: depth must be positive, got " + std::to_string(z));
  const double R = cfg_.aperture_radius_m(), l = cfg_.psi_reference_wavelength_nm * 1e-9;
  const double inv = std::isinf(z) ? 0.0 : 1.0 / z;
  return kPi * R * R / l * (inv - 1.0 / cfg_.focus_distance_m);  // Eq. 20
}

double Optics::depth_from_psi(double psi) const {
  const double R = cfg_.aperture_radius_m(), l = cfg_.psi_reference_wavelength_nm * 1e-9;
  const double inv = psi * l / (kPi * R * R) + 1.0 / cfg_.focus_distance_m;  // Eq. 68
  return inv <= 0 ? std::numeric_limits<double>::infinity() : 1.0 / inv;
}

double Optics::mask_phase_scale(double lambda_nm) const {
  const double lr = cfg_.psi_reference_wavelength_nm;
  double disp = 1.0;
  if (cfg_.mask.glass == "soda-lime") disp = (soda_lime_index(lambda_nm) - 1) / (soda_lime_index(lr) - 1);
  return lr / lambda_nm * disp;
}

double Optics::length_scale_px(double lambda_nm) const {
  const double zi_m = cfg_.image_distance_mm() * 1e-3;
  return lambda_nm * 1e-9 * zi_m / cfg_.aperture_radius_m() / (cfg_.sensor.pixel_pitch_um * 1e-6);
}

double Optics::mask_phase_ref(double rho) const {
  const auto& r = cfg_.mask.radii;
  for (std::size_t k = 0; k + 1 < r.size(); ++k)
    if (rho >= r[k] && rho < r[k + 1]) return cfg_.mask.phases_rad[k];
  if (!r.empty() && rho == r.back() && rho == 1.0) return cfg_.mask.phases_rad.back();
  return 0.0;
}

double Optics::zernike_phase_ref(double rho, double theta) const {
  double p = 0;
  for (auto& [k, v] : cfg_.zernike_rad)
    if (k != 0) p += v * zernike(k, rho, theta);
  return p;
}

double Optics::pupil_phase(double rho, double theta, double psi, double lambda_nm) const {
  const double s = psi_scale(lambda_nm);
  return s * (psi * rho * rho + zernike_phase_ref(rho, theta)) + mask_phase_scale(lambda_nm) * mask_phase_ref(rho);
}

double Optics::hankel_phase_rate(double lambda_nm, double r_max_px, double psi_abs) const {
  const double s = length_scale_px(lambda_nm), sc = psi_scale(lambda_nm);
  double zslope = 0;
  for (auto& [k, v] : cfg_.zernike_rad) zslope += std::fabs(v) * (k == 8 ? 12 : k == 3 ? 4 : 0);
  return 2 * kPi * r_max_px / s + sc * (2 * psi_abs + zslope);
}

Optics::RadialNodes Optics::radial_nodes(double lambda_nm, double r_max_px, double psi_abs) const {
  // Highest phase rate in rho of the integrand J0(2 pi r rho / s) exp(i phase(rho)); Gauss-Legendre
  // with omega L / 2 + 16 nodes integrates such an oscillation to near machine precision.
  const double omega = hankel_phase_rate(lambda_nm, r_max_px, psi_abs);
  RadialNodes n;
  std::vector<double> x, w;
  for (std::size_t z = 0; z + 1 < edges_.size(); ++z) {
    const double a = edges_[z], b = edges_[z + 1], L = b - a;
    if (L <= 0) continue;
    int cnt = int(std::ceil(omega * L * 0.5)) + 16;
    gauss_legendre(cnt, x, w);
    for (int i = 0; i < cnt; ++i) {
      n.rho.push_back(a + 0.5 * L * (x[i] + 1));
      n.weight.push_back(0.5 * L * w[i]);
    }
  }
  return n;
}

namespace {
TableCache& cache() {
  static TableCache c;
  return c;
}
}  // namespace

void Optics::pixel_kernel_symmetric(double lambda_nm, double psi, int half, std::vector<double>& out,
                                    std::vector<double>* d_out) const {
  const double s = length_scale_px(lambda_nm);
  const double fc = 2.0 / s;
  const double r_max = std::sqrt(2.0) * (half + 0.5) + 1.0;

  // Kernel table, cached per (wavelength, half size, node count); Psi beyond the config range needs
  // more nodes and gets its own table.
  const double psi_abs = std::max({std::fabs(cfg_.psi_min), std::fabs(cfg_.psi_max), std::fabs(psi)});
  const RadialNodes nodes = radial_nodes(lambda_nm, r_max, psi_abs);
  std::string key(reinterpret_cast<const char*>(&lambda_nm), sizeof(double));
  key.append(reinterpret_cast<const char*>(&s), sizeof(double));
  key.append(reinterpret_cast<const char*>(&half), sizeof(int));
  key.append(reinterpret_cast<const char*>(nodes.rho.data()), nodes.rho.size() * sizeof(double));
  key.append(reinterpret_cast<const char*>(nodes.weight.data()), nodes.weight.size() * sizeof(double));
  std::shared_ptr<const HankelTable> tab;
  {
    std::lock_guard lk(cache().mu);
    auto it = cache().tables.find(key);
    if (it != cache().tables.end()) tab = it->second;
  }
  if (!tab) {
    auto t = std::make_shared<HankelTable>();
    t->dr = radial_step_px(fc);
    const int nr = int(std::ceil(r_max / t->dr)) + 4;
    t->rho = nodes.rho;
    t->weight = nodes.weight;
    t->K = hankel_matrix(nodes.rho, nodes.weight, s, t->dr, nr);
    std::lock_guard lk(cache().mu);
    tab = cache().tables.emplace(key, t).first->second;
  }

  // Pupil samples at the nodes (Eq. 19-21, 37-40) and the field on the radial grid.
  const int nj = int(tab->rho.size());
  const double sc = psi_scale(lambda_nm), mc = mask_phase_scale(lambda_nm);
  Eigen::VectorXd pr(nj), pi(nj), dpr(nj), dpi(nj);
  for (int j = 0; j < nj; ++j) {
    const double r = tab->rho[j];
    const double ph = sc * (psi * r * r + zernike_phase_ref(r, 0)) + mc * mask_phase_ref(r);
    pr[j] = std::cos(ph);
    pi[j] = std::sin(ph);
    // d/dPsi of exp(i ph) = i sc r^2 exp(i ph)
    dpr[j] = -sc * r * r * pi[j];
    dpi[j] = sc * r * r * pr[j];
  }
  Eigen::VectorXd hr = tab->K * pr, hi = tab->K * pi;
  const double norm = 1.0 / (kPi * s * s);  // unit total energy: integral |P|^2 = pi
  std::vector<double> I(hr.size()), dI;
  for (Eigen::Index i = 0; i < hr.size(); ++i) I[i] = (hr[i] * hr[i] + hi[i] * hi[i]) * norm;
  if (d_out) {
    Eigen::VectorXd dhr = tab->K * dpr, dhi = tab->K * dpi;
    dI.resize(hr.size());
    for (Eigen::Index i = 0; i < hr.size(); ++i) dI[i] = 2 * (hr[i] * dhr[i] + hi[i] * dhi[i]) * norm;
  }

  // Pixel integration over one octant, mirrored to the whole kernel.
  const int n = 2 * half + 1;
  out.assign(std::size_t(n) * n, 0.0);
  if (d_out) d_out->assign(out.size(), 0.0);
  const double inv_dr = 1.0 / tab->dr;
  for (int m = 0; m <= half; ++m)
    for (int k = 0; k <= m; ++k) {
      double v = 0, dv = 0;
      for (int a = 0; a < q_; ++a)
        for (int b = 0; b < q_; ++b) {
          const double x = m + gl_x_[a], y = k + gl_x_[b];
          const double t = std::sqrt(x * x + y * y) * inv_dr, w = gl_w_[a] * gl_w_[b];
          v += w * catmull_rom(I, t);
          if (d_out) dv += w * catmull_rom(dI, t);
        }
      const int xs[2] = {m, k};
      for (int sw = 0; sw < 2; ++sw) {
        const int X = xs[sw], Y = xs[1 - sw];
        for (int sx : {-1, 1})
          for (int sy : {-1, 1}) {
            const std::size_t idx = std::size_t(half + sy * Y) * n + (half + sx * X);
            out[idx] = v;
            if (d_out) (*d_out)[idx] = dv;
          }
      }
    }
}

void Optics::radial_field(double lambda_nm, double psi, const std::vector<double>& r_px, std::vector<cd>& a,
                          std::vector<cd>* da) const {
  if (!symmetric_) throw Error("radial_field: the pupil is not radially symmetric");
  double rmax = 0;
  for (double r : r_px) rmax = std::max(rmax, r);
  const double s = length_scale_px(lambda_nm), sc = psi_scale(lambda_nm), mc = mask_phase_scale(lambda_nm);
  const double psi_abs = std::max({std::fabs(cfg_.psi_min), std::fabs(cfg_.psi_max), std::fabs(psi)});
  const RadialNodes nodes = radial_nodes(lambda_nm, rmax, psi_abs);
  const std::size_t nj = nodes.rho.size();
  std::vector<cd> p(nj);
  for (std::size_t j = 0; j < nj; ++j) {
    const double rho = nodes.rho[j];
    const double ph = sc * (psi * rho * rho + zernike_phase_ref(rho, 0)) + mc * mask_phase_ref(rho);
    p[j] = 2 * kPi * rho * nodes.weight[j] * std::polar(1.0, ph);
  }
  a.assign(r_px.size(), 0.0);
  if (da) da->assign(r_px.size(), 0.0);
  for (std::size_t i = 0; i < r_px.size(); ++i) {
    cd acc = 0, dacc = 0;
    for (std::size_t j = 0; j < nj; ++j) {
      const cd t = ::j0(2 * kPi * r_px[i] * nodes.rho[j] / s) * p[j];
      acc += t;
      if (da) dacc += cd(0, sc * nodes.rho[j] * nodes.rho[j]) * t;
    }
    a[i] = acc;
    if (da) (*da)[i] = dacc;
  }
}

RadialQuadrature panel_quadrature(int panels, int nodes) {
  if (panels < 1 || nodes < 1) throw Error("panel_quadrature: panels and nodes must be positive");
  std::vector<double> x, w;
  gauss_legendre(nodes, x, w);
  RadialQuadrature q;
  for (int p = 0; p < panels; ++p)
    for (int i = 0; i < nodes; ++i) {
      q.rho.push_back((p + 0.5 * (x[i] + 1)) / panels);
      q.weight.push_back(0.5 * w[i] / panels);
    }
  return q;
}

PsfOperator Optics::psf_operator(int channel, int size, const RadialQuadrature* given) const {
  if (!symmetric_) throw Error("psf_operator: the pupil is not radially symmetric");
  if (channel < 0 || channel >= channel_count()) throw Error("psf_operator: channel index out of range");
  if (size < 1 || size % 2 == 0) throw Error("psf_operator: kernel size must be odd and positive");
  const int half = size / 2;
  PsfOperator op;
  op.size = size;
  // Octant pixels (m, k), 0 <= k <= m <= half, in the order pixel_kernel_symmetric visits them.
  std::vector<std::pair<int, int>> oct;
  for (int m = 0; m <= half; ++m)
    for (int k = 0; k <= m; ++k) oct.push_back({m, k});
  op.octant_of_pixel.assign(std::size_t(size) * size, 0);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const int ax = std::abs(x - half), ay = std::abs(y - half);
      const int m = std::max(ax, ay), k = std::min(ax, ay);
      op.octant_of_pixel[std::size_t(y) * size + x] = m * (m + 1) / 2 + k;
    }
  const double r_max = std::sqrt(2.0) * (half + 0.5) + 1.0;
  const double psi_abs = std::max(std::fabs(cfg_.psi_min), std::fabs(cfg_.psi_max));
  for (const auto& sample : spectra_[channel]) {
    const double lam = sample.wavelength_nm, s = length_scale_px(lam);
    PsfOperator::Sample o;
    o.wavelength_nm = lam;
    o.weight = sample.weight;
    o.psi_scale = psi_scale(lam);
    o.mask_scale = mask_phase_scale(lam);
    o.norm = 1.0 / (kPi * s * s);
    const RadialNodes nodes = given ? *given : radial_nodes(lam, r_max, psi_abs);
    o.rho = nodes.rho;
    for (double r : nodes.rho) o.zernike_ref.push_back(zernike_phase_ref(r, 0));
    const double dr = radial_step_px(2.0 / s);
    const int nr = int(std::ceil(r_max / dr)) + 4;
    o.hankel = hankel_matrix(nodes.rho, nodes.weight, s, dr, nr);
    o.pixel = Eigen::MatrixXd::Zero(Eigen::Index(oct.size()), nr);
    for (std::size_t p = 0; p < oct.size(); ++p)
      for (int a = 0; a < q_; ++a)
        for (int b = 0; b < q_; ++b) {
          const double x = oct[p].first + gl_x_[a], y = oct[p].second + gl_x_[b];
          std::size_t idx[4];
          double w[4];
          catmull_rom_taps(std::size_t(nr), std::sqrt(x * x + y * y) / dr, idx, w);
          for (int t = 0; t < 4; ++t) o.pixel(Eigen::Index(p), Eigen::Index(idx[t])) += gl_w_[a] * gl_w_[b] * w[t];
        }
    op.samples.push_back(std::move(o));
  }
  return op;
}

std::vector<double> Optics::radial_intensity(double lambda_nm, double psi, const std::vector<double>& r_px) const {
  std::vector<cd> a;
  radial_field(lambda_nm, psi, r_px, a, nullptr);
  const double s = length_scale_px(lambda_nm);
  std::vector<double> out;
  for (auto& v : a) out.push_back(std::norm(v) / (kPi * s * s));
  return out;
}

int Optics::pupil_samples_mft(double lambda_nm, int size, double psi_abs) const {
  const double s = length_scale_px(lambda_nm), sc = psi_scale(lambda_nm);
  double zslope = 0;
  for (auto& [k, v] : cfg_.zernike_rad) zslope += std::fabs(v) * (k == 8 ? 12 : k == 0 ? 0 : 6);
  const double grad = sc * (2 * psi_abs + zslope);  // phase change per unit rho
  // Per pupil cell (2/M): the pupil phase changes by at most pi/32, and so does the Fourier kernel
  // exp(-i 2 pi xi u / s) at the kernel's edge u = size/2 (which also keeps the MFT's period s M / 2
  // far beyond the kernel). The midpoint rule's error is then ~ (pi/32)^2 / 24 ~ 4e-4.
  int m = std::max({64, int(std::ceil(64 * grad / kPi)), int(std::ceil(64.0 * (size / 2 + 1) / s))});
  if (m > 8192)
    throw Error("pupil sampling would need " + std::to_string(m) + " samples across the aperture (|Psi| = " +
                format_number(psi_abs) + ", kernel " + std::to_string(size) + " px); reduce the Psi range or kernel size");
  return m + (m % 2);
}

void Optics::pixel_kernel_mft(double lambda_nm, double psi, int half, std::vector<double>& out,
                              std::vector<double>* d_out) const {
  const int n = 2 * half + 1;
  const double s = length_scale_px(lambda_nm), sc = psi_scale(lambda_nm), mc = mask_phase_scale(lambda_nm);
  const double psi_abs = std::max({std::fabs(cfg_.psi_min), std::fabs(cfg_.psi_max), std::fabs(psi)});
  const int M = pupil_samples_mft(lambda_nm, n, psi_abs);
  const double d = 2.0 / M;
  // Cell values of the pupil: the centre sample where the phase is smooth, the 16 x 16 sub-sample
  // average in cells that a ring edge or the aperture rim crosses (edges integrated, not staircased).
  Eigen::MatrixXcd P(M, M), dP(M, M);
  for (int l = 0; l < M; ++l)
    for (int j = 0; j < M; ++j) {
      const double x0 = -1 + j * d, y0 = -1 + l * d;
      const double rn = std::hypot(std::max({0.0, x0, -(x0 + d)}), std::max({0.0, y0, -(y0 + d)}));
      const double rf = std::hypot(std::max(std::fabs(x0), std::fabs(x0 + d)), std::max(std::fabs(y0), std::fabs(y0 + d)));
      if (rn >= 1) {
        P(l, j) = dP(l, j) = 0;
        continue;
      }
      bool edge = false;
      for (double e : edges_)
        if (e > 0 && rn < e && rf > e) edge = true;
      const int S = edge ? 16 : 1;
      cd acc = 0, dacc = 0;
      for (int a = 0; a < S; ++a)
        for (int b = 0; b < S; ++b) {
          const double xi = x0 + (a + 0.5) / S * d, eta = y0 + (b + 0.5) / S * d;
          const double r = std::hypot(xi, eta);
          if (r > 1) continue;
          const double th = std::atan2(eta, xi);
          const double ph = sc * (psi * r * r + zernike_phase_ref(r, th)) + mc * mask_phase_ref(r);
          const cd e = std::polar(1.0, ph);
          acc += e;
          dacc += cd(0, sc * r * r) * e;
        }
      P(l, j) = acc / double(S * S) * (d * d);
      dP(l, j) = dacc / double(S * S) * (d * d);
    }
  const int L = n * q_;
  Eigen::MatrixXcd A(L, M);  // A[k, j] = exp(-i 2 pi xi_j u_k / s)
  for (int k = 0; k < L; ++k) {
    const double u = (k / q_ - half) + gl_x_[k % q_];
    for (int j = 0; j < M; ++j) A(k, j) = std::polar(1.0, -2 * kPi * (-1 + (j + 0.5) * d) * u / s);
  }
  Eigen::MatrixXcd F = A * P * A.transpose();  // rows: v (eta), columns: u (xi)
  Eigen::MatrixXcd dF;
  if (d_out) dF = A * dP * A.transpose();
  const double norm = 1.0 / (kPi * s * s);
  out.assign(std::size_t(n) * n, 0.0);
  if (d_out) d_out->assign(out.size(), 0.0);
  for (int ky = 0; ky < L; ++ky)
    for (int kx = 0; kx < L; ++kx) {
      const double w = gl_w_[ky % q_] * gl_w_[kx % q_] * norm;
      const std::size_t idx = std::size_t(ky / q_) * n + kx / q_;
      out[idx] += w * std::norm(F(ky, kx));
      if (d_out) (*d_out)[idx] += w * 2 * std::real(std::conj(F(ky, kx)) * dF(ky, kx));
    }
}

Kernel Optics::channel_psf_raw(int channel, double psi, int size, Kernel* derivative) const {
  if (channel < 0 || channel >= channel_count()) throw Error("channel_psf: channel index out of range");
  if (size < 1 || size % 2 == 0) throw Error("channel_psf: kernel size must be odd and positive");
  if (!std::isfinite(psi)) throw Error("channel_psf: Psi must be finite");
  const int half = size / 2;
  Kernel k;
  k.size = size;
  k.v.assign(std::size_t(size) * size, 0.0);
  if (derivative) {
    derivative->size = size;
    derivative->v.assign(k.v.size(), 0.0);
  }
  std::vector<double> tmp, dtmp;
  for (const auto& sample : spectra_[channel]) {
    if (symmetric_ && !force_mft_)
      pixel_kernel_symmetric(sample.wavelength_nm, psi, half, tmp, derivative ? &dtmp : nullptr);
    else
      pixel_kernel_mft(sample.wavelength_nm, psi, half, tmp, derivative ? &dtmp : nullptr);
    for (std::size_t i = 0; i < tmp.size(); ++i) k.v[i] += sample.weight * tmp[i];
    if (derivative)
      for (std::size_t i = 0; i < tmp.size(); ++i) derivative->v[i] += sample.weight * dtmp[i];
  }
  k.captured_energy = k.sum();
  if (derivative) derivative->captured_energy = k.captured_energy;
  return k;
}

Kernel Optics::channel_psf(int channel, double psi, int size) const {
  Kernel k;
  if (size > 0) {
    k = channel_psf_raw(channel, psi, size);
  } else {
    // Grow the kernel until it holds the requested energy share (the PSF's total is 1 by Parseval).
    const int max_size = cfg_.psf.max_kernel_px, min_size = cfg_.psf.min_kernel_px;
    Kernel full = channel_psf_raw(channel, psi, max_size);
    const int H = max_size / 2;
    int chosen = max_size;
    // Energy of centred squares of half-width h, from the full kernel.
    std::vector<double> ring(H + 1, 0.0);
    for (int y = 0; y < max_size; ++y)
      for (int x = 0; x < max_size; ++x) ring[std::max(std::abs(x - H), std::abs(y - H))] += full.at(x, y);
    double acc = 0;
    for (int h = 0; h <= H; ++h) {
      acc += ring[h];
      if (2 * h + 1 >= min_size && acc >= cfg_.psf.energy_fraction) {
        chosen = 2 * h + 1;
        break;
      }
    }
    const int off = H - chosen / 2;
    k.size = chosen;
    k.v.resize(std::size_t(chosen) * chosen);
    for (int y = 0; y < chosen; ++y)
      for (int x = 0; x < chosen; ++x) k.v[std::size_t(y) * chosen + x] = full.at(x + off, y + off);
    k.captured_energy = k.sum();
  }
  const double e = k.sum();
  if (!(e > 0)) throw Error("channel_psf: the kernel holds no energy (Psi " + format_number(psi) + ")");
  for (auto& v : k.v) v /= e;
  return k;
}

std::vector<std::vector<Kernel>> Optics::psf_bank() const {
  const int n = cfg_.psi_count(), nc = channel_count();
  std::vector<std::vector<Kernel>> bank(n, std::vector<Kernel>(nc));
  // Warm the Hankel tables once so the parallel loop only reads them.
  for (int c = 0; c < nc; ++c) channel_psf(c, cfg_.psi_at(0));
#pragma omp parallel for schedule(dynamic)
  for (int i = 0; i < n * nc; ++i) bank[i / nc][i % nc] = channel_psf(i % nc, cfg_.psi_at(i / nc));
  return bank;
}

Image Optics::psf_image(double psi) const {
  std::vector<Kernel> ks;
  int size = 1;
  for (int c = 0; c < channel_count(); ++c) {
    ks.push_back(channel_psf(c, psi));
    size = std::max(size, ks.back().size);
  }
  std::vector<std::string> names;
  for (auto& ch : cfg_.channels) names.push_back(ch.name);
  Image img(size, size, names);
  for (int c = 0; c < channel_count(); ++c) {
    const int off = (size - ks[c].size) / 2;
    for (int y = 0; y < ks[c].size; ++y)
      for (int x = 0; x < ks[c].size; ++x) img.at(x + off, y + off, c) = float(ks[c].at(x, y));
  }
  return img;
}

std::complex<double> Optics::otf(int channel, double psi, double fx, double fy, bool with_pixel) const {
  // OTF(f) = (1/pi) * integral P(xi + nu/2) P*(xi - nu/2) d^2 xi, nu = s f (Eq. 13-14), evaluated on
  // the overlap of the two shifted unit discs by composite Gauss-Legendre quadrature.
  static std::vector<double> gx, gw;
  static std::once_flag once;
  std::call_once(once, [] { gauss_legendre(8, gx, gw); });
  cd total = 0;
  for (const auto& sample : spectra_[channel]) {
    const double lam = sample.wavelength_nm, s = length_scale_px(lam);
    const double nx = s * fx, ny = s * fy, d = std::hypot(nx, ny);
    if (d >= 2) continue;
    const double ux = d > 0 ? nx / d : 1, uy = d > 0 ? ny / d : 0;  // unit vector along nu
    const double amax = 1 - d / 2;
    const int panels = 48;
    cd acc = 0;
    for (int pa = 0; pa < panels; ++pa) {
      const double a0 = -amax + 2 * amax * pa / panels, a1 = a0 + 2 * amax / panels;
      for (int ia = 0; ia < 8; ++ia) {
        const double a = 0.5 * (a0 + a1) + 0.5 * (a1 - a0) * gx[ia], wa = 0.5 * (a1 - a0) * gw[ia];
        const double bmax = std::sqrt(std::max(0.0, 1 - (std::fabs(a) + d / 2) * (std::fabs(a) + d / 2)));
        for (int pb = 0; pb < panels; ++pb) {
          const double b0 = -bmax + 2 * bmax * pb / panels, b1 = b0 + 2 * bmax / panels;
          for (int ib = 0; ib < 8; ++ib) {
            const double b = 0.5 * (b0 + b1) + 0.5 * (b1 - b0) * gx[ib], wb = 0.5 * (b1 - b0) * gw[ib];
            // Point in pupil coordinates: a along nu, b across.
            const double x = a * ux - b * uy, y = a * uy + b * ux;
            const double x1 = x + nx / 2, y1 = y + ny / 2, x2 = x - nx / 2, y2 = y - ny / 2;
            const double r1 = std::min(1.0, std::hypot(x1, y1)), r2 = std::min(1.0, std::hypot(x2, y2));
            const double p1 = pupil_phase(r1, std::atan2(y1, x1), psi, lam);
            const double p2 = pupil_phase(r2, std::atan2(y2, x2), psi, lam);
            acc += wa * wb * std::polar(1.0, p1 - p2);
          }
        }
      }
    }
    total += sample.weight * acc / kPi;
  }
  if (with_pixel) {
    auto sinc = [](double x) { return x == 0 ? 1.0 : std::sin(kPi * x) / (kPi * x); };
    total *= sinc(fx) * sinc(fy);
  }
  return total;
}

}  // namespace phasebench::simulate
