// The coded image against references written from the models' definitions alone, pixel by pixel,
// sharing nothing with the production code but the kernels (no canvas, padding, FFT or layer
// helpers): every algorithm (layers: direct and FFT; tiles: FFT and scatter) and both models, on
// kernels that are asymmetric in x and in y (coma), so a flipped, transposed or correlated kernel
// fails; layered, striped and per-pixel scattered maps (every front/back ordering), odd and tiny
// sizes, one bin and all 141 bins.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "phasebench/core/error.h"
#include "phasebench/core/rng.h"
#include "phasebench/simulate/imaging.h"
#include "phasebench/simulate/psi_map.h"

using namespace phasebench;
using namespace phasebench::simulate;

namespace {
// Coma along x and along y: kernels with no mirror or point symmetry.
CameraConfig coma_camera(int max_px) {
  CameraConfig c = load_camera("thesis-kowa");
  c.zernike_rad[6] = 1.6;
  c.zernike_rad[7] = -1.1;
  c.psf.max_kernel_px = max_px;
  c.psf.min_kernel_px = 5;
  return c;
}

// Reflect-101 written out, independently of the production reflect_index.
int mirror(int i, int n) {
  if (n == 1) return 0;
  while (i < 0 || i >= n) i = i < 0 ? -i : 2 * (n - 1) - i;
  return i;
}

// The linear model by its definition: out(p) = sum_q I(q) h_{bin(q)}(p - q) over the reflected plane,
// written as a gather: out(p) = sum_d h_{bin(p - d)}(d) I(p - d).
Image reference_linear(const Image& rgb, const PsiMap& m, PsfCache& psfs) {
  int R = 0;
  for (int b : m.occupied_bins()) R = std::max(R, psfs.radius(b));
  Image out(rgb.width, rgb.height, rgb.channel_names);
  for (int c = 0; c < rgb.channels; ++c)
    for (int y = 0; y < rgb.height; ++y)
      for (int x = 0; x < rgb.width; ++x) {
        double s = 0;
        for (int qy = y - R; qy <= y + R; ++qy)
          for (int qx = x - R; qx <= x + R; ++qx) {
            const int sx = mirror(qx, rgb.width), sy = mirror(qy, rgb.height);
            const Kernel& k = psfs.kernels(m.bin[std::size_t(sy) * rgb.width + sx])[std::size_t(c)];
            const int r = k.size / 2, dx = x - qx, dy = y - qy;
            if (std::abs(dx) > r || std::abs(dy) > r) continue;
            s += k.at(dx + r, dy + r) * rgb.at(sx, sy, c);
          }
        out.at(x, y, c) = float(s);
      }
  return out;
}

// The occlusion model (Ikoma et al. 2021) by its definition, per output pixel: for each occupied bin
// k from far to near, l_k = h_k * (I M_k) / E_k, a_k = h_k * M_k / E_k with E_k = h_k * (sum_{j <= k}
// M_j), and out = l_k + (1 - a_k) out; a layer is absent where E_k <= 1e-6.
Image reference_occlusion(const Image& rgb, const PsiMap& m, PsfCache& psfs) {
  const std::vector<int> bins = m.occupied_bins();
  Image out(rgb.width, rgb.height, rgb.channel_names, 0.0f);
  for (int c = 0; c < rgb.channels; ++c)
    for (int y = 0; y < rgb.height; ++y)
      for (int x = 0; x < rgb.width; ++x) {
        double o = 0;
        for (int b : bins) {
          const Kernel& k = psfs.kernels(b)[std::size_t(c)];
          const int r = k.size / 2;
          double l = 0, a = 0, e = 0;
          for (int dy = -r; dy <= r; ++dy)
            for (int dx = -r; dx <= r; ++dx) {
              const int sx = mirror(x - dx, rgb.width), sy = mirror(y - dy, rgb.height);
              const int qb = m.bin[std::size_t(sy) * rgb.width + sx];
              const double h = k.at(dx + r, dy + r);
              if (qb == b) l += h * rgb.at(sx, sy, c), a += h;
              if (qb <= b) e += h;
            }
          if (e > 1e-6) o = l / e + (1 - std::clamp(a / e, 0.0, 1.0)) * o;
        }
        out.at(x, y, c) = float(o);
      }
  return out;
}

// The grouped occlusion model (ImagingOptions::occlusion_group_bins = G) by its definition, per
// output pixel: occupied bins in groups floor(b / G); for each group g from far to near,
// L = sum over the group's pixels q of h_{bin(q)}(p - q) I(q), A the same with I = 1,
// E = A + sum over pixels q of the groups behind g of h_ref(g)(p - q), ref(g) the group's occupied
// bin nearest its middle (ties: the lower), and out = L / E + (1 - A / E) out where E > 1e-6.
Image reference_grouped(const Image& rgb, const PsiMap& m, PsfCache& psfs, int G) {
  const std::vector<int> bins = m.occupied_bins();
  std::vector<int> groups, refs;
  for (int b : bins) {
    const int g = b / G;
    const double mid = g * G + (G - 1) / 2.0;
    if (groups.empty() || groups.back() != g) groups.push_back(g), refs.push_back(b);
    else if (std::fabs(b - mid) < std::fabs(refs.back() - mid)) refs.back() = b;
  }
  int R = 0;
  for (int b : bins) R = std::max(R, psfs.radius(b));
  auto h = [&](int bin, int c, int dx, int dy) {
    const Kernel& k = psfs.kernels(bin)[std::size_t(c)];
    const int r = k.size / 2;
    return std::abs(dx) > r || std::abs(dy) > r ? 0.0 : double(k.at(dx + r, dy + r));
  };
  Image out(rgb.width, rgb.height, rgb.channel_names, 0.0f);
  for (int c = 0; c < rgb.channels; ++c)
    for (int y = 0; y < rgb.height; ++y)
      for (int x = 0; x < rgb.width; ++x) {
        double o = 0;
        for (std::size_t gi = 0; gi < groups.size(); ++gi) {
          double l = 0, a = 0, behind = 0;
          for (int dy = -R; dy <= R; ++dy)
            for (int dx = -R; dx <= R; ++dx) {
              const int sx = mirror(x - dx, rgb.width), sy = mirror(y - dy, rgb.height);
              const int qb = m.bin[std::size_t(sy) * rgb.width + sx];
              if (qb / G == groups[gi]) {
                const double w = h(qb, c, dx, dy);
                l += w * rgb.at(sx, sy, c), a += w;
              } else if (qb / G < groups[gi]) {
                behind += h(refs[gi], c, dx, dy);
              }
            }
          const double e = a + behind;
          if (e > 1e-6) o = l / e + (1 - std::clamp(a / e, 0.0, 1.0)) * o;
        }
        out.at(x, y, c) = float(o);
      }
  return out;
}

Image random_rgb(int w, int h, std::uint64_t seed) {
  Image img(w, h, 3);
  Rng rng(seed);
  for (auto& v : img.data) v = float(0.05 + 0.9 * rng.uniform());
  return img;
}

enum class Layout { Blocks, Stripes, Scattered };
PsiMap make_map(const CameraConfig& cfg, int w, int h, const std::vector<double>& psis, Layout layout, std::uint64_t seed) {
  Image psi(w, h, 1);
  Rng rng(seed);
  const int block = 7;
  std::vector<double> per((w / block + 1) * (h / block + 1));
  for (auto& v : per) v = psis[rng.below(psis.size())];
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double p = 0;
      if (layout == Layout::Blocks) p = per[std::size_t(y / block) * (w / block + 1) + x / block];
      else if (layout == Layout::Stripes) p = psis[std::size_t((x + 2 * y) / 5) % psis.size()];
      else p = psis[rng.below(psis.size())];
      psi.at(x, y) = float(p);
    }
  return psi_map_from_psi(cfg, psi);
}

double max_rel_diff(const Image& a, const Image& b) {
  double m = 0, peak = 1e-12;
  for (std::size_t i = 0; i < a.data.size(); ++i) {
    m = std::max(m, double(std::fabs(a.data[i] - b.data[i])));
    peak = std::max(peak, double(std::fabs(b.data[i])));
  }
  return m / peak;
}

struct Algo {
  const char* name;
  ImagingAlgorithm algorithm;
  int direct_max, tile, scatter;
};
const std::vector<Algo> kAlgorithms = {
    {"layers-direct", ImagingAlgorithm::Layers, 1000, 0, 0},
    {"layers-fft", ImagingAlgorithm::Layers, 0, 0, 0},
    {"tiles-fft", ImagingAlgorithm::Tiles, 7, 8, 0},
    {"tiles-fft-large", ImagingAlgorithm::Tiles, 7, 64, 0},
    {"tiles-scatter", ImagingAlgorithm::Tiles, 7, 8, 1000000},
    {"auto", ImagingAlgorithm::Auto, 7, 0, 48},
};

void check_all(const CameraConfig& cfg, const Image& rgb, const PsiMap& m, const std::string& what) {
  const Optics optics(cfg);
  PsfCache psfs(optics);
  for (BlurModel model : {BlurModel::Linear, BlurModel::Occlusion}) {
    const Image ref = model == BlurModel::Linear ? reference_linear(rgb, m, psfs) : reference_occlusion(rgb, m, psfs);
    for (const Algo& a : kAlgorithms) {
      ImagingOptions o;
      o.model = model;
      o.algorithm = a.algorithm;
      o.direct_max_kernel_px = a.direct_max;
      o.tile_px = a.tile;
      o.scatter_max_pixels = a.scatter;
      ImagingStats st;
      const Image got = form_coded_image(rgb, m, psfs, o, &st);
      EXPECT_LT(max_rel_diff(got, ref), 1e-5) << what << ", " << to_string(model) << ", " << a.name << " (" << st.algorithm << ")";
    }
  }
}
}  // namespace

TEST(ImagingReference, KernelsAreAsymmetricInBothAxes) {
  const Optics o(coma_camera(15));
  const Kernel k = o.channel_psf(1, 2.0);
  const int r = k.size / 2;
  double xflip = 0, yflip = 0, transpose = 0;
  for (int y = 0; y < k.size; ++y)
    for (int x = 0; x < k.size; ++x) {
      xflip = std::max(xflip, std::fabs(k.at(x, y) - k.at(2 * r - x, y)));
      yflip = std::max(yflip, std::fabs(k.at(x, y) - k.at(x, 2 * r - y)));
      transpose = std::max(transpose, std::fabs(k.at(x, y) - k.at(y, x)));
    }
  double peak = *std::max_element(k.v.begin(), k.v.end());
  EXPECT_GT(xflip, 0.05 * peak);
  EXPECT_GT(yflip, 0.05 * peak);
  EXPECT_GT(transpose, 0.05 * peak);
}

TEST(ImagingReference, LayeredMapsEveryOrdering) {
  const CameraConfig cfg = coma_camera(13);
  check_all(cfg, random_rgb(37, 29, 1), make_map(cfg, 37, 29, {-4, 0, 3.3, 8, 10}, Layout::Blocks, 2), "blocks 37x29");
  check_all(cfg, random_rgb(31, 23, 3), make_map(cfg, 31, 23, {10, -2, 5}, Layout::Stripes, 4), "stripes 31x23");
}

TEST(ImagingReference, ScatteredPerPixelBins) {
  const CameraConfig cfg = coma_camera(11);
  check_all(cfg, random_rgb(33, 27, 5), make_map(cfg, 33, 27, {-4, -1.2, 0.1, 2, 4.4, 6, 7.7, 9.9}, Layout::Scattered, 6), "scattered 33x27");
}

TEST(ImagingReference, TinyOddOneBinAndAllBins) {
  const CameraConfig cfg = coma_camera(9);
  check_all(cfg, random_rgb(1, 1, 7), make_map(cfg, 1, 1, {3}, Layout::Blocks, 8), "1x1");
  check_all(cfg, random_rgb(3, 5, 9), make_map(cfg, 3, 5, {-4, 10}, Layout::Scattered, 10), "3x5");
  check_all(cfg, random_rgb(17, 13, 11), make_map(cfg, 17, 13, {6.6}, Layout::Blocks, 12), "one bin 17x13");
  // Every one of the 141 bins of the Psi grid, once or more (the symmetric thesis-kowa kernels here:
  // 423 coma kernels by the matrix Fourier transform would take a minute; asymmetry is checked above).
  CameraConfig sym = load_camera("thesis-kowa");
  sym.psf.max_kernel_px = 9;
  std::vector<double> all;
  for (int k = 0; k < sym.psi_count(); ++k) all.push_back(sym.psi_at(k));
  Image psi(19, 17, 1);
  for (int i = 0; i < 19 * 17; ++i) psi.data[std::size_t(i)] = float(all[std::size_t(i * 7) % all.size()]);
  const PsiMap every = psi_map_from_psi(sym, psi);
  ASSERT_EQ(every.occupied_bins().size(), std::size_t(sym.psi_count()));
  check_all(sym, random_rgb(19, 17, 14), every, "all 141 bins 19x17");
}

// The grouped occlusion model's tiles against its definition: groups of 2, 3 and 7 bins and one
// group holding every bin (the normalised linear model), on the layered, striped and scattered maps.
TEST(ImagingReference, GroupedOcclusionMatchesItsDefinition) {
  const CameraConfig cfg = coma_camera(11);
  const Optics optics(cfg);
  PsfCache psfs(optics);
  struct Case {
    std::string what;
    Image rgb;
    PsiMap map;
  };
  const std::vector<Case> cases = {
      {"blocks 29x23", random_rgb(29, 23, 21), make_map(cfg, 29, 23, {-4, -3.9, 0, 0.2, 3.3, 8, 10}, Layout::Blocks, 22)},
      {"stripes 31x19", random_rgb(31, 19, 23), make_map(cfg, 31, 19, {10, -2, -1.9, 5, 5.1}, Layout::Stripes, 24)},
      {"scattered 23x21", random_rgb(23, 21, 25), make_map(cfg, 23, 21, {-4, -1.2, -1.1, 0.1, 2, 4.4, 6, 7.7, 9.9}, Layout::Scattered, 26)},
  };
  for (const Case& k : cases)
    for (int G : {2, 3, 7, 1000}) {
      const Image ref = reference_grouped(k.rgb, k.map, psfs, G);
      for (const Algo& a : kAlgorithms) {
        if (a.algorithm == ImagingAlgorithm::Layers) continue;
        ImagingOptions o;
        o.model = BlurModel::Occlusion;
        o.algorithm = a.algorithm;
        o.tile_px = a.tile;
        o.scatter_max_pixels = a.scatter;
        o.occlusion_group_bins = G;
        ImagingStats st;
        const Image got = form_coded_image(k.rgb, k.map, psfs, o, &st);
        EXPECT_EQ(st.algorithm, "tiles") << k.what;
        EXPECT_LT(max_rel_diff(got, ref), 1e-5) << k.what << ", G " << G << ", " << a.name;
      }
    }
  // The definition itself: G = 1 is the exact occlusion model, and the grouped model differs from it.
  const Case& k = cases[2];
  EXPECT_LT(max_rel_diff(reference_grouped(k.rgb, k.map, psfs, 1), reference_occlusion(k.rgb, k.map, psfs)), 1e-6);
  EXPECT_GT(max_rel_diff(reference_grouped(k.rgb, k.map, psfs, 7), reference_occlusion(k.rgb, k.map, psfs)), 1e-4);
  ImagingOptions layers;
  layers.algorithm = ImagingAlgorithm::Layers;
  layers.occlusion_group_bins = 3;
  EXPECT_THROW(form_coded_image(k.rgb, k.map, psfs, layers), UsageError);
  layers.occlusion_group_bins = 0;
  layers.algorithm = ImagingAlgorithm::Auto;
  EXPECT_THROW(form_coded_image(k.rgb, k.map, psfs, layers), UsageError);
}

// Uniform radiance stays uniform through the grouped model (L_g = c A_g), as through the exact one.
TEST(ImagingReference, GroupedOcclusionKeepsUniformRadianceUniform) {
  const CameraConfig cfg = coma_camera(11);
  const Optics optics(cfg);
  PsfCache psfs(optics);
  Image flat(41, 33, 3, 0.5f);
  const PsiMap m = make_map(cfg, 41, 33, {-4, -2, 0, 0.3, 2, 4.4, 6, 8, 10}, Layout::Scattered, 31);
  for (int G : {1, 4, 20}) {
    ImagingOptions o;
    o.occlusion_group_bins = G;
    const Image got = form_coded_image(flat, m, psfs, o);
    double worst = 0;
    for (float v : got.data) worst = std::max(worst, std::fabs(double(v) - 0.5));
    EXPECT_LT(worst, 2e-6) << "G " << G;
  }
}
