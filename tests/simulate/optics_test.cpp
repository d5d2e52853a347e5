#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>

#include "phasebench/core/error.h"
#include "phasebench/simulate/optics.h"

using namespace phasebench;
using namespace phasebench::simulate;

namespace {
CameraConfig clear() { return load_camera("clear"); }
CameraConfig with_mask(std::vector<double> radii, std::vector<double> phases) {
  CameraConfig c = clear();
  c.mask.radii = std::move(radii);
  c.mask.phases_rad = std::move(phases);
  return c;
}
double max_abs_diff(const Kernel& a, const Kernel& b) {
  double m = 0;
  for (std::size_t i = 0; i < a.v.size(); ++i) m = std::max(m, std::fabs(a.v[i] - b.v[i]));
  return m;
}
double max_value(const Kernel& a) { return *std::max_element(a.v.begin(), a.v.end()); }
}  // namespace

TEST(Optics, GaussLegendreIntegratesPolynomialsExactly) {
  std::vector<double> x, w;
  gauss_legendre(7, x, w);
  for (int p = 0; p <= 13; ++p) {
    double s = 0;
    for (int i = 0; i < 7; ++i) s += w[i] * std::pow(x[i], p);
    EXPECT_NEAR(s, p % 2 ? 0.0 : 2.0 / (p + 1), 1e-13) << p;
  }
}

TEST(Optics, ClearApertureInFocusMtfEqualsEq15AtEachWavelength) {
  Optics o(clear());
  for (int c = 0; c < 3; ++c) {
    const double fc = o.cutoff_cycles_per_px(o.config().channels[c].wavelength_nm);
    for (int i = 0; i <= 20; ++i) {
      const double nu = i / 20.0;
      EXPECT_NEAR(std::abs(o.otf(c, 0.0, nu * fc, 0)), diffraction_limited_mtf(nu), 2e-3) << "channel " << c << " nu " << nu;
    }
    // Rotational symmetry of the OTF.
    EXPECT_NEAR(std::abs(o.otf(c, 0.0, 0.3 * fc * 0.6, 0.3 * fc * 0.8)), diffraction_limited_mtf(0.3), 2e-3);
  }
}

TEST(Optics, AiryFirstZeroAt122LambdaF) {
  Optics o(clear());
  const auto& cfg = o.config();
  const double n_w = cfg.image_distance_mm() / cfg.aperture_diameter_mm();  // working F-number
  for (const auto& ch : cfg.channels) {
    const double expect_px = 1.2196698912665045 * ch.wavelength_nm * 1e-3 * n_w / cfg.sensor.pixel_pitch_um;
    // Golden-section search for the first minimum of the point-sampled intensity.
    double a = 0.9 * expect_px, b = 1.1 * expect_px;
    for (int it = 0; it < 80; ++it) {
      double m1 = b - 0.618033988 * (b - a), m2 = a + 0.618033988 * (b - a);
      auto v = o.radial_intensity(ch.wavelength_nm, 0.0, {m1, m2});
      if (v[0] < v[1]) b = m2;
      else a = m1;
    }
    EXPECT_NEAR(0.5 * (a + b), expect_px, 1e-4 * expect_px) << ch.name;
    EXPECT_LT(o.radial_intensity(ch.wavelength_nm, 0.0, {expect_px})[0], 1e-10);
  }
}

TEST(Optics, PsfScaleTracksWavelength) {
  // Same Psi_lambda * lambda: the red, green and blue defocus blurs have the same geometric size,
  // and at focus the Airy pattern scales with lambda. Measure the second moment at focus.
  Optics o(clear());
  double r2[3];
  for (int c = 0; c < 3; ++c) {
    auto k = o.channel_psf_raw(c, 0.0, 31);
    double s = 0, m = 0;
    for (int y = 0; y < 31; ++y)
      for (int x = 0; x < 31; ++x) {
        double d2 = (x - 15) * (x - 15) + (y - 15) * (y - 15);
        if (d2 > 2.5 * 2.5) continue;  // core only
        s += k.at(x, y);
        m += k.at(x, y) * d2;
      }
    r2[c] = m / s;
  }
  EXPECT_GT(r2[0], r2[1]);
  EXPECT_GT(r2[1], r2[2]);
}

TEST(Optics, HankelPathEqualsMatrixFourierTransform) {
  // The fast radially symmetric path and the general 2-D MFT path compute the same pixels.
  Optics o(load_camera("thesis-kowa"));
  Optics m(load_camera("thesis-kowa"));
  m.force_mft(true);
  for (double psi : {0.0, 3.0, -4.0, 10.0})
    for (int c = 0; c < 3; ++c) {
      auto a = o.channel_psf_raw(c, psi, 41), b = m.channel_psf_raw(c, psi, 41);
      double num = 0, den = 0;
      for (std::size_t i = 0; i < a.v.size(); ++i) {
        num += (a.v[i] - b.v[i]) * (a.v[i] - b.v[i]);
        den += a.v[i] * a.v[i];
      }
      // The MFT is a midpoint rule on a pupil grid with phase steps <= pi/32 (error ~4e-4); the
      // Hankel path against a brute-force 2-D pupil quadrature: HankelPsfEqualsBruteForcePupilQuadrature.
      EXPECT_LT(std::sqrt(num / den), 1e-3) << "psi " << psi << " channel " << c;
      std::printf("psi %5.1f channel %d: relative L2 difference %.2e\n", psi, c, std::sqrt(num / den));
    }
}

// An independent truth for the Hankel PSF: the coherent field at every pixel-quadrature point
// straight from the 2-D pupil integral A(x, y) = int int P(rho, theta) exp(-i 2 pi rho (x cos theta +
// y sin theta) / s) rho drho dtheta (Gauss-Legendre in rho split at the ring edges, the trapezoid
// rule in theta, which is spectrally accurate for a periodic integrand), |A|^2 / (pi s^2), summed
// with the pixel quadrature weights, over the channel's wavelengths. No Hankel table, radial grid,
// interpolation or octant mirroring is shared with the production path. Two masks whose node counts
// coincide are computed one after the other: a table cached for one must never serve the other.
namespace {
double brute_force_pixel(const Optics& o, int channel, double psi, int px, int py) {
  const auto& cfg = o.config();
  std::vector<double> edges{0.0};
  for (double r : cfg.mask.radii)
    if (r > edges.back() && r < 1) edges.push_back(r);
  edges.push_back(1.0);
  std::vector<double> gx, gw, qx, qw;
  gauss_legendre(48, gx, gw);
  const int q = o.pixel_quadrature_nodes();
  gauss_legendre(q, qx, qw);
  const int n_theta = 256;
  double total = 0;
  for (const auto& sample : o.spectrum(channel)) {
    const double lam = sample.wavelength_nm, s = o.length_scale_px(lam);
    // Pupil nodes and values (weights include rho drho dtheta).
    std::vector<double> rho, w;
    std::vector<std::complex<double>> p;
    for (std::size_t e = 0; e + 1 < edges.size(); ++e)
      for (std::size_t i = 0; i < gx.size(); ++i) {
        const double r = edges[e] + 0.5 * (edges[e + 1] - edges[e]) * (gx[i] + 1);
        rho.push_back(r);
        w.push_back(0.5 * (edges[e + 1] - edges[e]) * gw[i] * r * (2 * M_PI / n_theta));
        p.push_back(std::polar(1.0, o.pupil_phase(r, 0.0, psi, lam)));
      }
    double pixel = 0;
    for (int a = 0; a < q; ++a)
      for (int b = 0; b < q; ++b) {
        const double x = px + 0.5 * qx[a], y = py + 0.5 * qx[b];
        std::complex<double> acc = 0;
        for (int t = 0; t < n_theta; ++t) {
          const double th = 2 * M_PI * t / n_theta, proj = x * std::cos(th) + y * std::sin(th);
          for (std::size_t j = 0; j < rho.size(); ++j) acc += w[j] * p[j] * std::polar(1.0, -2 * M_PI * rho[j] * proj / s);
        }
        pixel += 0.25 * qw[a] * qw[b] * std::norm(acc) / (M_PI * s * s);
      }
    total += sample.weight * pixel;
  }
  return total;
}
}  // namespace

TEST(Optics, HankelPsfEqualsBruteForcePupilQuadrature) {
  struct Case {
    CameraConfig cfg;
    double psi;
  };
  std::vector<Case> cases;
  cases.push_back({clear(), 0.0});
  cases.push_back({clear(), 5.5});
  cases.push_back({load_camera("thesis-kowa"), 3.3});
  cases.push_back({load_camera("thesis-kowa"), -4.0});
  // Two masks used nowhere else, one after the other (the node counts of their panels agree).
  cases.push_back({with_mask({0.43, 0.77, 1.0}, {6.2, 12.3}), 2.0});
  cases.push_back({with_mask({0.47, 0.73, 1.0}, {6.2, 12.3}), 2.0});
  for (const Case& c : cases) {
    const Optics o(c.cfg);
    const int size = 9, half = size / 2, ch = 1;
    const Kernel k = o.channel_psf_raw(ch, c.psi, size);
    const double peak = max_value(k);
    double worst = 0;
    for (const auto& [x, y] : std::vector<std::pair<int, int>>{{0, 0}, {1, 0}, {2, 1}, {3, 3}, {4, 0}, {4, 2}, {-3, 1}, {2, -4}}) {
      const double ref = brute_force_pixel(o, ch, c.psi, x, y);
      worst = std::max(worst, std::fabs(k.at(half + x, half + y) - ref) / peak);
    }
    EXPECT_LT(worst, 1e-5) << "radii[0] " << (c.cfg.mask.radii.empty() ? 0.0 : c.cfg.mask.radii[0]) << " psi " << c.psi;
    std::printf("mask %s psi %4.1f: max |Hankel - brute force| / peak = %.2e\n", c.cfg.mask.radii.empty() ? "clear" : "rings", c.psi, worst);
  }
}

TEST(Optics, AnalyticDerivativeEqualsCentralDifferences) {
  Optics o(load_camera("thesis-kowa"));
  for (double psi : {-3.0, 0.0, 2.5, 9.0})
    for (int c = 0; c < 3; ++c) {
      Kernel d;
      o.channel_psf_raw(c, psi, 33, &d);
      const double h = 1e-4;
      auto p = o.channel_psf_raw(c, psi + h, 33), m = o.channel_psf_raw(c, psi - h, 33);
      double num = 0, den = 0;
      for (std::size_t i = 0; i < d.v.size(); ++i) {
        double fd = (p.v[i] - m.v[i]) / (2 * h);
        num += (fd - d.v[i]) * (fd - d.v[i]);
        den += d.v[i] * d.v[i];
      }
      EXPECT_LT(std::sqrt(num / den), 1e-4) << "psi " << psi << " channel " << c;
    }
}

TEST(Optics, RealPupilPsfIsEvenInPsi) {
  // Phases 0 or pi make the pupil real, so P(-Psi) = conj(P(Psi)) and h(-Psi) = h(Psi) (rotated).
  CameraConfig c = with_mask({0.0, 0.5, 0.75, 1.0}, {M_PI, 0.0, M_PI});
  Optics o(c);
  const int blue = 2;  // the reference wavelength, where the phases are exactly 0 and pi
  for (double psi : {1.0, 4.0, 7.5}) {
    auto a = o.channel_psf_raw(blue, psi, 41), b = o.channel_psf_raw(blue, -psi, 41);
    EXPECT_LT(max_abs_diff(a, b), 1e-9 * max_value(a)) << psi;
  }
  // A general mask is not symmetric.
  Optics k(load_camera("thesis-kowa"));
  auto a = k.channel_psf_raw(0, 3.0, 41), b = k.channel_psf_raw(0, -3.0, 41);
  EXPECT_GT(max_abs_diff(a, b), 1e-3 * max_value(a));
}

TEST(Optics, EnergyIsConservedClearApertureAgainstEncircledEnergy) {
  // Airy: encircled energy 1 - J0(x)^2 - J1(x)^2, x = pi r / (lambda N). A square of half-width H
  // holds more than the inscribed disc and less than the circumscribed one.
  Optics o(clear());
  const auto& cfg = o.config();
  const double n_w = cfg.image_distance_mm() / cfg.aperture_diameter_mm();
  for (int c = 0; c < 3; ++c) {
    const double lam_px = cfg.channels[c].wavelength_nm * 1e-3 / cfg.sensor.pixel_pitch_um;
    auto ee = [&](double r) {
      double x = M_PI * r / (lam_px * n_w);
      return 1 - ::j0(x) * ::j0(x) - ::j1(x) * ::j1(x);
    };
    for (int size : {31, 201}) {
      auto k = o.channel_psf_raw(c, 0.0, size);
      const double h = size / 2 + 0.5;
      EXPECT_GT(k.sum(), ee(h) - 1e-5) << size;
      EXPECT_LT(k.sum(), ee(h * std::sqrt(2.0)) + 1e-5) << size;
    }
  }
}

TEST(Optics, EnergyIsConservedForAllPsi) {
  // With the mask, the pixel energies of ever larger kernels grow towards the PSF's unit total (the
  // rest is the diffraction tail of the aperture and ring edges) and never exceed it.
  Optics o(load_camera("thesis-kowa"));
  for (double psi = -4; psi <= 10; psi += 2)
    for (int c = 0; c < 3; ++c) {
      auto k1 = o.channel_psf_raw(c, psi, 101), k2 = o.channel_psf_raw(c, psi, 401);
      EXPECT_LE(k2.sum(), 1.0 + 1e-6) << psi;
      EXPECT_GT(k2.sum(), k1.sum()) << psi;
      EXPECT_GT(k2.sum(), 0.98) << "psi " << psi << " channel " << c;
    }
}

TEST(Optics, NormalisedKernelsSumToOneAndAreOddAndCentred) {
  Optics o(load_camera("thesis-kowa"));
  // The unit-sum kernel is the raw pixel energies divided by their sum, and the captured energy it
  // reports is that sum (computed here from the unnormalised kernel, not from the normalised one).
  for (double psi : {-2.5, 6.0})
    for (int c = 0; c < 3; ++c) {
      const Kernel k = o.channel_psf(c, psi), raw = o.channel_psf_raw(c, psi, k.size);
      EXPECT_NEAR(k.captured_energy, raw.sum(), 1e-12);
      EXPECT_GT(k.captured_energy, 0.9);
      EXPECT_LT(k.captured_energy, 1.0);
      for (std::size_t i = 0; i < k.v.size(); ++i) EXPECT_NEAR(k.v[i], raw.v[i] / raw.sum(), 1e-12);
    }
  for (double psi : {-4.0, 0.0, 10.0}) {
    Image img = o.psf_image(psi);
    EXPECT_EQ(img.width % 2, 1);
    EXPECT_EQ(img.width, img.height);
    for (int c = 0; c < 3; ++c) {
      double s = 0, mx = 0, my = 0;
      for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) {
          s += img.at(x, y, c);
          mx += img.at(x, y, c) * x;
          my += img.at(x, y, c) * y;
        }
      EXPECT_NEAR(s, 1.0, 1e-5);
      EXPECT_NEAR(mx / s, img.width / 2, 1e-4);
      EXPECT_NEAR(my / s, img.height / 2, 1e-4);
    }
  }
}

TEST(Optics, PixelIntegrationConvergesAndDiffersFromPointSamples) {
  // Gauss-Legendre pixel integration against a brute-force 41 x 41 midpoint sum of point samples.
  CameraConfig c = load_camera("thesis-kowa");
  Optics o(c);
  c.psf.pixel_integration = false;
  Optics pt(c);
  const double lam = c.channels[2].wavelength_nm;
  auto k = o.channel_psf_raw(2, 2.0, 7);
  for (int y = 3; y < 7; ++y)
    for (int x = y; x < 7; ++x) {
      const int S = 41;
      std::vector<double> r;
      for (int a = 0; a < S; ++a)
        for (int b = 0; b < S; ++b) r.push_back(std::hypot(x - 3 + (a + 0.5) / double(S) - 0.5, y - 3 + (b + 0.5) / double(S) - 0.5));
      auto v = o.radial_intensity(lam, 2.0, r);
      double s = 0;
      for (double t : v) s += t / (S * S);
      EXPECT_NEAR(k.at(x, y), s, 2e-4 * max_value(k)) << x << "," << y;
    }
  auto p = pt.channel_psf_raw(2, 2.0, 7);
  EXPECT_GT(max_abs_diff(k, p), 1e-3 * max_value(k));
}

TEST(Optics, PolychromaticChannelIsTheWeightedSum) {
  CameraConfig c = clear();
  c.channels[1].spectrum_nm = {500, 560};
  c.channels[1].spectrum_weight = {1, 3};
  Optics poly(c);
  CameraConfig a = clear(), b = clear();
  a.channels[1].wavelength_nm = 500;
  b.channels[1].wavelength_nm = 560;
  auto kp = poly.channel_psf_raw(1, 2.0, 21), ka = Optics(a).channel_psf_raw(1, 2.0, 21),
       kb = Optics(b).channel_psf_raw(1, 2.0, 21);
  for (std::size_t i = 0; i < kp.v.size(); ++i) EXPECT_NEAR(kp.v[i], 0.25 * ka.v[i] + 0.75 * kb.v[i], 1e-12);
}

TEST(Optics, AsymmetricAberrationsUseTheMftAndBreakSymmetry) {
  CameraConfig c = clear();
  c.zernike_rad[6] = 2.0;  // coma along x
  Optics o(c);
  EXPECT_FALSE(o.radially_symmetric());
  auto k = o.channel_psf_raw(2, 0.0, 21);
  EXPECT_GT(std::fabs(k.at(7, 10) - k.at(13, 10)), 1e-3 * max_value(k));  // x asymmetric
  EXPECT_NEAR(k.at(10, 7), k.at(10, 13), 1e-6 * max_value(k));            // y mirror-symmetric
}

TEST(Optics, SoftExtremePsiRefusesToAlias) {
  CameraConfig c = load_camera("thesis-kowa");
  Optics o(c);
  // Beyond the config range the Hankel nodes grow with |Psi|; far beyond, the MFT refuses.
  auto k = o.channel_psf(2, 40.0);
  EXPECT_NEAR(k.sum(), 1.0, 1e-9);
  Optics m(c);
  m.force_mft(true);
  EXPECT_THROW(m.channel_psf_raw(2, 2000.0, 9), Error);
}

TEST(Optics, SodaLimeDispersionIsSmallAndNormal) {
  EXPECT_NEAR(soda_lime_index(589.3), 1.523, 0.002);
  EXPECT_GT(soda_lime_index(450), soda_lime_index(600));
  CameraConfig c = load_camera("thesis-kowa");
  c.mask.glass = "soda-lime";
  Optics o(c);
  EXPECT_LT(o.mask_phase_scale(600), o.psi_scale(600));
  EXPECT_NEAR(o.mask_phase_scale(450), 1.0, 1e-12);
}
