// The low-rank PSF basis and the imaging through it (issue 19), against independent truths: every
// bin's kernel rebuilt here from the components and coefficients; the coded image against the
// linear model's definition written as a direct sum (exact kernels per bin, or the exact PSF of each
// pixel's unquantised Psi), within the stated bound; asymmetric (coma) kernels, so a flipped or
// transposed component fails; odd and tiny sizes; the same bytes at any thread count.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "phasebench/core/error.h"
#include "phasebench/core/parallel.h"
#include "phasebench/core/rng.h"
#include "phasebench/simulate/imaging.h"
#include "phasebench/simulate/psf_basis.h"
#include "phasebench/simulate/psi_map.h"

using namespace phasebench;
using namespace phasebench::simulate;

namespace {
int mirror(int i, int n) {
  if (n == 1) return 0;
  while (i < 0 || i >= n) i = i < 0 ? -i : 2 * (n - 1) - i;
  return i;
}

// out(p) = sum_q I(q) h_q(p - q) over the reflected plane, h_q the kernel of pixel q (any size).
Image direct_sum(const Image& rgb, const std::vector<std::vector<const Kernel*>>& kernel_of /* [pixel][channel] */) {
  int R = 0;
  for (const auto& ks : kernel_of)
    for (const Kernel* k : ks) R = std::max(R, k->size / 2);
  Image out(rgb.width, rgb.height, rgb.channel_names);
  for (int c = 0; c < rgb.channels; ++c)
    for (int y = 0; y < rgb.height; ++y)
      for (int x = 0; x < rgb.width; ++x) {
        double s = 0;
        for (int qy = y - R; qy <= y + R; ++qy)
          for (int qx = x - R; qx <= x + R; ++qx) {
            const int sx = mirror(qx, rgb.width), sy = mirror(qy, rgb.height);
            const Kernel& k = *kernel_of[std::size_t(sy) * rgb.width + sx][std::size_t(c)];
            const int r = k.size / 2, dx = x - qx, dy = y - qy;
            if (std::abs(dx) > r || std::abs(dy) > r) continue;
            s += k.at(dx + r, dy + r) * rgb.at(sx, sy, c);
          }
        out.at(x, y, c) = float(s);
      }
  return out;
}

Image random_rgb(int w, int h, std::uint64_t seed) {
  Image img(w, h, 3);
  Rng rng(seed);
  for (auto& v : img.data) v = float(0.05 + 0.9 * rng.uniform());
  return img;
}

double max_abs_diff(const Image& a, const Image& b) {
  double m = 0;
  for (std::size_t i = 0; i < a.data.size(); ++i) m = std::max(m, double(std::fabs(a.data[i] - b.data[i])));
  return m;
}
double peak(const Image& a) {
  double m = 0;
  for (float v : a.data) m = std::max(m, double(std::fabs(v)));
  return m;
}

// Coma along x and y (no mirror or point symmetry), on a coarse Psi grid: its kernels come from the
// matrix Fourier transform (about 0.1 s each), so 15 bins x 3 channels.
CameraConfig coma_camera() {
  CameraConfig c = load_camera("thesis-kowa");
  c.zernike_rad[6] = 1.6;
  c.zernike_rad[7] = -1.1;
  c.psf.max_kernel_px = 13;
  c.psf.min_kernel_px = 5;
  c.psi_step = 1.0;
  return c;
}
CameraConfig small_kowa() {
  CameraConfig c = load_camera("thesis-kowa");
  c.psf.max_kernel_px = 15;
  return c;
}

Image lowrank(const Image& rgb, const PsiMap& m, PsfCache& psfs, double tol, bool continuous, ImagingStats* st = nullptr,
              int tile_px = 0) {
  ImagingOptions o;
  o.tile_px = tile_px;
  o.model = BlurModel::Linear;
  o.lowrank_tolerance = tol;
  o.continuous_psi = continuous;
  return form_coded_image(rgb, m, psfs, o, st);
}

// The linear model with the exact kernel of each pixel's bin, by the direct sum.
Image exact_bins(const Image& rgb, const PsiMap& m, PsfCache& psfs) {
  std::vector<std::vector<const Kernel*>> ks(m.bin.size());
  for (std::size_t i = 0; i < m.bin.size(); ++i)
    for (const Kernel& k : psfs.kernels(m.bin[i])) ks[i].push_back(&k);
  return direct_sum(rgb, ks);
}
}  // namespace

TEST(PsfBasis, EveryBinsKernelWithinTheBoundAndLowRank) {
  const CameraConfig cfg = load_camera("thesis-kowa");  // the real 97-129 px kernels
  const Optics optics(cfg);
  PsfCache psfs(optics);
  const PsfBasis& loose = psfs.basis(1e-3);
  const PsfBasis& tight = psfs.basis(1e-6);
  for (const PsfBasis* b : {&loose, &tight})
    for (int c = 0; c < b->channels(); ++c) {
      EXPECT_LE(b->bound(c), b->tolerance());
      const int S = b->size();
      double worst = 0;
      for (int bin = 0; bin < cfg.psi_count(); ++bin) {
        // Rebuilt here: sum_k a_k B_k.
        std::vector<double> h(std::size_t(S) * S, 0.0);
        for (int k = 0; k < b->rank(c); ++k)
          for (std::size_t i = 0; i < h.size(); ++i) h[i] += b->coefficients(c, bin)[k] * b->component(c, k)[i];
        worst = std::max(worst, kernel_l1_distance(psfs.kernels(bin)[std::size_t(c)], h, S));
      }
      EXPECT_LE(worst, b->bound(c) * (1 + 1e-9) + 1e-15) << "channel " << c;
      EXPECT_GT(worst, 0.25 * b->bound(c)) << "the stated bound is the real worst case, not a loose one";
      // The family is low rank: far fewer components than bins, more for the tighter tolerance.
      EXPECT_LE(loose.rank(c), 20);
      EXPECT_LT(loose.rank(c), tight.rank(c));
      EXPECT_LE(tight.rank(c), 60);
    }
  // Components orthonormal.
  for (int k = 0; k < loose.rank(2); ++k)
    for (int j = 0; j <= k; ++j) {
      double d = 0;
      for (std::size_t i = 0; i < loose.component(2, k).size(); ++i) d += loose.component(2, k)[i] * loose.component(2, j)[i];
      EXPECT_NEAR(d, j == k ? 1.0 : 0.0, 1e-9);
    }
  EXPECT_THROW(psfs.basis(0.0), UsageError);
  EXPECT_THROW(psfs.basis(-1.0), UsageError);
}

TEST(PsfBasis, LowRankImagingWithinTheBoundOnAsymmetricKernels) {
  const CameraConfig cfg = coma_camera();
  const Optics optics(cfg);
  PsfCache psfs(optics);
  struct Case {
    int w, h;
    std::vector<double> psis;
    bool scattered;
  };
  const std::vector<Case> cases = {{37, 29, {-4, 0, 3, 8, 10}, false}, {33, 27, {-4, -1, 2, 5, 7, 9}, true},
                                   {1, 1, {3}, false},           {3, 5, {-4, 10}, true},
                                   {17, 13, {6}, false}};
  for (double tol : {1e-2, 1e-5}) {
    const PsfBasis& basis = psfs.basis(tol);
    double bound = 0;
    for (int c = 0; c < 3; ++c) bound = std::max(bound, basis.bound(c));
    int seed = 1;
    for (const Case& cs : cases) {
      Image psi(cs.w, cs.h, 1);
      Rng rng(std::uint64_t(seed++));
      for (int y = 0; y < cs.h; ++y)
        for (int x = 0; x < cs.w; ++x)
          psi.at(x, y) = float(cs.scattered ? cs.psis[rng.below(cs.psis.size())] : cs.psis[std::size_t((x / 7 + 3 * (y / 7)) % int(cs.psis.size()))]);
      const PsiMap m = psi_map_from_psi(cfg, psi);
      const Image rgb = random_rgb(cs.w, cs.h, std::uint64_t(seed++));
      const Image ref = exact_bins(rgb, m, psfs);
      ImagingStats st;
      const Image got = lowrank(rgb, m, psfs, tol, false, &st);
      EXPECT_EQ(st.algorithm, "lowrank");
      const double err = max_abs_diff(got, ref);
      EXPECT_LE(err, bound * peak(rgb) + 1e-5 * peak(ref)) << cs.w << "x" << cs.h << " tolerance " << tol;
      if (tol > 1e-3 && cs.w > 3) {
        EXPECT_GT(err, 1e-5 * peak(ref)) << "a loose basis must show its error (the test can fail)";
      }
    }
  }
}

// The tiled layout (overlap-save windows, one task per tile and channel) against the direct sum and
// against the whole-frame layout: tile sides that divide the frame and ones that leave a partial
// last row and column, tiles smaller than the kernel, one-pixel frames; quantised and continuous.
TEST(PsfBasis, TiledLowRankEqualsTheWholeFrame) {
  // Quantised on the coma camera (asymmetric kernels: a window offset or flip by one pixel fails);
  // continuous on the small thesis-kowa (the coma camera's continuous bound takes 126 slow PSFs).
  const CameraConfig coma = coma_camera(), kowa = small_kowa();
  const Optics coma_optics(coma), kowa_optics(kowa);
  PsfCache coma_psfs(coma_optics), kowa_psfs(kowa_optics);
  const double tol = 1e-5;
  struct Case {
    int w, h, tile;
  };
  int seed = 40;
  for (const Case& cs : std::vector<Case>{{37, 29, 8}, {37, 29, 13}, {36, 24, 12}, {37, 29, 3}, {5, 1, 2}, {1, 1, 1}}) {
    for (bool continuous : {false, true}) {
      const CameraConfig& cfg = continuous ? kowa : coma;
      PsfCache& psfs = continuous ? kowa_psfs : coma_psfs;
      Image psi(cs.w, cs.h, 1);
      Rng rng(std::uint64_t(seed++));
      for (auto& v : psi.data) v = float(-4.0 + 14.0 * rng.uniform());
      const PsiMap m = psi_map_from_psi(cfg, psi);
      const Image rgb = random_rgb(cs.w, cs.h, std::uint64_t(seed++));
      ImagingStats frame_st, tile_st;
      const Image frame = lowrank(rgb, m, psfs, tol, continuous, &frame_st, 1 << 20);
      const Image tiled = lowrank(rgb, m, psfs, tol, continuous, &tile_st, cs.tile);
      EXPECT_EQ(frame_st.tile_px, 0);
      const std::string what = std::to_string(cs.w) + "x" + std::to_string(cs.h) + " tile " + std::to_string(cs.tile) +
                               (continuous ? " continuous" : " bins");
      if (std::max(cs.w, cs.h) > cs.tile) {
        EXPECT_EQ(tile_st.tile_px, cs.tile) << what;
        EXPECT_EQ(tile_st.tiles, ((cs.w + cs.tile - 1) / cs.tile) * ((cs.h + cs.tile - 1) / cs.tile)) << what;
      }
      EXPECT_LE(max_abs_diff(tiled, frame), 1e-5 * peak(frame)) << what;
      if (!continuous) {
        const PsfBasis& basis = psfs.basis(tol);
        double bound = 0;
        for (int c = 0; c < 3; ++c) bound = std::max(bound, basis.bound(c));
        EXPECT_LE(max_abs_diff(tiled, exact_bins(rgb, m, psfs)), bound * peak(rgb) + 1e-5 * peak(frame)) << what;
      }
    }
  }
}

TEST(PsfBasis, ContinuousPsiAgainstTheExactPsfOfEveryPixel) {
  const CameraConfig cfg = small_kowa();
  const Optics optics(cfg);
  PsfCache psfs(optics);
  const int W = 23, H = 19;
  Image psi(W, H, 1);
  Rng rng(21);
  for (auto& v : psi.data) v = float(-4.0 + 14.0 * rng.uniform());  // off the 0.1 grid, almost surely
  const PsiMap m = psi_map_from_psi(cfg, psi);
  const Image rgb = random_rgb(W, H, 22);
  // The exact PSF of each pixel's own Psi (sizes by the energy rule, as channel_psf gives them).
  std::vector<std::vector<Kernel>> own(m.bin.size());
  std::vector<std::vector<const Kernel*>> ptr(m.bin.size());
  for (std::size_t i = 0; i < m.bin.size(); ++i)
    for (int c = 0; c < 3; ++c) own[i].push_back(optics.channel_psf(c, m.psi_continuous[i]));
  for (std::size_t i = 0; i < m.bin.size(); ++i)
    for (const Kernel& k : own[i]) ptr[i].push_back(&k);
  const Image ref = direct_sum(rgb, ptr);
  const double tol = 1e-5;
  ImagingStats st;
  const Image got = lowrank(rgb, m, psfs, tol, true, &st);
  const PsfBasis& basis = psfs.basis(tol);
  double bound = 0;
  for (int c = 0; c < 3; ++c) bound = std::max(bound, basis.continuous_error(c));
  EXPECT_DOUBLE_EQ(st.lowrank_bound, bound);
  EXPECT_LE(max_abs_diff(got, ref), bound * peak(rgb) + 1e-5 * peak(ref));
  // Sharper: the image equals the direct sum with the basis's own kernel at each pixel's Psi
  // (coefficients_at rebuilt into a kernel here), to float rounding.
  std::vector<std::vector<Kernel>> model(m.bin.size());
  for (std::size_t i = 0; i < m.bin.size(); ++i) {
    ptr[i].clear();
    for (int c = 0; c < 3; ++c) {
      std::vector<double> a(std::size_t(basis.rank(c)));
      basis.coefficients_at(c, m.psi_continuous[i], a.data());
      Kernel k;
      k.size = basis.size();
      k.v.assign(std::size_t(k.size) * k.size, 0.0);
      for (int j = 0; j < basis.rank(c); ++j)
        for (std::size_t t = 0; t < k.v.size(); ++t) k.v[t] += a[std::size_t(j)] * basis.component(c, j)[t];
      model[i].push_back(std::move(k));
    }
  }
  for (std::size_t i = 0; i < m.bin.size(); ++i)
    for (const Kernel& k : model[i]) ptr[i].push_back(&k);
  EXPECT_LE(max_abs_diff(got, direct_sum(rgb, ptr)), 1e-6 * peak(ref));
  // The quantised model is measurably further from the continuous truth than the continuous one.
  const Image quantised = exact_bins(rgb, m, psfs);
  EXPECT_GT(max_abs_diff(quantised, ref), 3 * max_abs_diff(got, ref));
  // At grid values the continuous coefficients are the bins' own.
  std::vector<double> a(std::size_t(basis.rank(1)));
  basis.coefficients_at(1, cfg.psi_at(37), a.data());
  for (int k = 0; k < basis.rank(1); ++k) EXPECT_NEAR(a[std::size_t(k)], basis.coefficients(1, 37)[k], 1e-12);
}

TEST(PsfBasis, SameBytesWhateverTheThreadCountAndClearErrors) {
  const CameraConfig cfg = small_kowa();
  const Optics optics(cfg);
  PsfCache psfs(optics);
  Image psi(61, 47, 1);
  for (int y = 0; y < 47; ++y)
    for (int x = 0; x < 61; ++x) psi.at(x, y) = float(-4 + 14.0 * ((x * 7 + y * 3) % 61) / 61.0);
  const PsiMap m = psi_map_from_psi(cfg, psi);
  const Image rgb = random_rgb(61, 47, 31);
  for (int tile : {0, 16})
    for (bool continuous : {false, true}) {
      set_thread_count(1);
      const Image one = lowrank(rgb, m, psfs, 1e-4, continuous, nullptr, tile);
      set_thread_count(2);
      const Image two = lowrank(rgb, m, psfs, 1e-4, continuous, nullptr, tile);
      set_thread_count(0);
      EXPECT_EQ(one.data, two.data) << (continuous ? "continuous" : "bins") << " tile " << tile;
    }
  ImagingOptions o;
  o.model = BlurModel::Occlusion;
  o.lowrank_tolerance = 1e-4;
  EXPECT_THROW(form_coded_image(rgb, m, psfs, o), UsageError);
  o.model = BlurModel::Linear;
  o.lowrank_tolerance = 0;
  o.continuous_psi = true;
  EXPECT_THROW(form_coded_image(rgb, m, psfs, o), UsageError);
}
