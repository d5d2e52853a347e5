#include "phasebench/methods/baseline/hyper_laplacian.h"

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "phasebench/core/error.h"
#include "phasebench/core/parallel.h"
#include "fft_canvas.h"

namespace phasebench::baseline {

double hyper_laplacian_shrink(double v, double beta, double alpha) {
  const double a = std::fabs(v), s = v < 0 ? -1.0 : 1.0;
  if (a == 0) return 0;
  if (alpha >= 1) return s * std::max(0.0, a - 1 / beta);  // soft thresholding
  // For w > 0, g(w) = alpha w^(alpha-1) + beta (w - a) is the derivative of the objective; it falls
  // to its minimum at w_m and rises after, so a local minimum exists in (0, a] only if g(w_m) < 0.
  const double wm = std::pow(alpha * (1 - alpha) / beta, 1 / (2 - alpha));
  if (wm >= a || alpha * std::pow(wm, alpha - 1) + beta * (wm - a) >= 0) return 0;
  double w = a;  // g(a) > 0 and g is convex on (w_m, a]: Newton from the right falls monotonically onto the root
  for (int i = 0; i < 60; ++i) {
    const double p = std::pow(w, alpha - 1), g = alpha * p + beta * (w - a), dg = alpha * (alpha - 1) * p / w + beta;
    const double next = std::max(wm, w - g / dg);
    if (std::fabs(next - w) <= 1e-14 * a) {
      w = next;
      break;
    }
    w = next;
  }
  const double e_root = std::pow(w, alpha) + 0.5 * beta * (w - a) * (w - a), e_zero = 0.5 * beta * a * a;
  return e_root < e_zero ? s * w : 0.0;
}

namespace {
// The w-step on a table (the paper's own speed-up): for one beta, w*(v) is 0 below a threshold and
// smooth above it, so the table holds the threshold and samples of the smooth branch; values
// beyond the table are solved directly.
class ShrinkTable {
 public:
  ShrinkTable(double beta, double alpha) : beta_(beta), alpha_(alpha) {
    // The threshold: the smallest v with a non-zero minimiser (bisection; w*(v) != 0 is monotone in v).
    double lo = 0, hi = kMax;
    if (hyper_laplacian_shrink(hi, beta, alpha) == 0) {
      threshold_ = kMax;
    } else {
      for (int i = 0; i < 80; ++i) {
        const double mid = 0.5 * (lo + hi);
        (hyper_laplacian_shrink(mid, beta, alpha) == 0 ? lo : hi) = mid;
      }
      threshold_ = hi;
    }
    step_ = (kMax - threshold_) / (kSamples - 1);
    table_.resize(kSamples);
    for (int i = 0; i < kSamples; ++i) table_[std::size_t(i)] = hyper_laplacian_shrink(threshold_ + i * step_, beta, alpha);
  }
  double operator()(double v) const {
    const double a = std::fabs(v);
    if (a < threshold_) return 0;
    if (a >= kMax || step_ <= 0) return hyper_laplacian_shrink(v, beta_, alpha_);
    const double t = (a - threshold_) / step_;
    const int i = std::min(int(t), kSamples - 2);
    const double f = t - i, w = table_[std::size_t(i)] * (1 - f) + table_[std::size_t(i) + 1] * f;
    return v < 0 ? -w : w;
  }

 private:
  static constexpr double kMax = 2.0;  // gradients of images in [0, 1] rarely leave [-2, 2]
  static constexpr int kSamples = 1 << 14;
  double beta_, alpha_, threshold_ = 0, step_ = 0;
  std::vector<double> table_;
};

// The tables of one (alpha, beta schedule), built once per process and shared (read-only) by every
// call: 27 ms to build, paid per layer and channel by the layered method otherwise.
std::shared_ptr<const std::vector<ShrinkTable>> shrink_tables(double alpha, const std::vector<double>& betas) {
  static std::mutex mutex;
  static std::map<std::vector<double>, std::shared_ptr<const std::vector<ShrinkTable>>> cache;
  std::vector<double> key{alpha};
  key.insert(key.end(), betas.begin(), betas.end());
  std::lock_guard<std::mutex> lock(mutex);
  auto& slot = cache[key];
  if (!slot) {
    auto tables = std::make_shared<std::vector<ShrinkTable>>();
    for (double b : betas) tables->emplace_back(b, alpha);
    slot = std::move(tables);
  }
  return slot;
}
}  // namespace

Image hyper_laplacian_deconvolve(const Image& rgb_in, const std::vector<simulate::Kernel>& psf, const HyperLaplacianOptions& opt) {
  if (!(opt.lambda > 0)) throw UsageError("hyper_laplacian_deconvolve: lambda must be positive");
  if (!(opt.alpha >= 0.3 && opt.alpha <= 1)) throw UsageError("hyper_laplacian_deconvolve: alpha must be in [0.3, 1]");
  if (!(opt.beta_start > 0) || !(opt.beta_rate > 1) || !(opt.beta_max >= opt.beta_start))
    throw UsageError("hyper_laplacian_deconvolve: need beta_start > 0, beta_rate > 1, beta_max >= beta_start");
  if (int(psf.size()) < rgb_in.channels) throw Error("hyper_laplacian_deconvolve: one PSF per channel is needed");
  std::vector<double> betas;
  for (double b = opt.beta_start; b <= opt.beta_max * (1 + 1e-9); b *= opt.beta_rate) betas.push_back(b);
  const auto shared_tables = shrink_tables(opt.alpha, betas);
  const std::vector<ShrinkTable>& tables = *shared_tables;

  Image rgb = rgb_in;
  // Channels are independent and write their own planes: in parallel (inside a parallel region, e.g.
  // the layers of layered.cpp, this runs on the calling thread).
  parallel_for(rgb.channels, [&](int c) {
    const simulate::Kernel& k = psf[std::size_t(c)];
    const int r = k.size / 2, w = rgb.width, h = rgb.height;
    cv::Mat img(h, w, CV_32F, rgb.plane(c));
    // Beyond the reflected margin the canvas repeats the border rows and columns, so the circular
    // gradients there are small, not a jump back to zero.
    FftCanvas fc = fft_canvas(img, k, CanvasFill::replicate);
    const int W = fc.image.cols, H = fc.image.rows;
    cv::Mat &x = fc.image, &kern = fc.kernel;
    cv::Mat fy, fk;
    cv::dft(x, fy, cv::DFT_COMPLEX_OUTPUT);
    cv::dft(kern, fk, cv::DFT_COMPLEX_OUTPUT);
    // Constant parts of the x-step: conj(K) Y, |K|^2 and |F1|^2 + |F2|^2 (forward differences).
    cv::Mat kty(H, W, CV_64FC2), k2(H, W, CV_64F), d2(H, W, CV_64F);
    for (int v = 0; v < H; ++v)
      for (int u = 0; u < W; ++u) {
        const auto& K = fk.at<cv::Vec2d>(v, u);
        const auto& Y = fy.at<cv::Vec2d>(v, u);
        kty.at<cv::Vec2d>(v, u) = {K[0] * Y[0] + K[1] * Y[1], K[0] * Y[1] - K[1] * Y[0]};
        k2.at<double>(v, u) = K[0] * K[0] + K[1] * K[1];
        d2.at<double>(v, u) = 4 - 2 * std::cos(2 * M_PI * u / W) - 2 * std::cos(2 * M_PI * v / H);
      }
    cv::Mat adj(H, W, CV_64F), fa;
    for (std::size_t it = 0; it < betas.size(); ++it) {
      const double beta = betas[it], ratio = opt.lambda / beta;
      const ShrinkTable& shrink = tables[it];
      // w-step on the forward differences of x, then the adjoint D1^T w1 + D2^T w2 (backward differences).
      cv::Mat w1(H, W, CV_64F), w2(H, W, CV_64F);
      for (int y = 0; y < H; ++y) {
        const double* xr = x.ptr<double>(y);
        const double* xd = x.ptr<double>((y + 1) % H);
        double* a = w1.ptr<double>(y);
        double* b = w2.ptr<double>(y);
        for (int u = 0; u < W; ++u) {
          a[u] = shrink(xr[(u + 1) % W] - xr[u]);
          b[u] = shrink(xd[u] - xr[u]);
        }
      }
      for (int y = 0; y < H; ++y) {
        const double* a = w1.ptr<double>(y);
        const double* b = w2.ptr<double>(y);
        const double* bu = w2.ptr<double>((y + H - 1) % H);
        double* o = adj.ptr<double>(y);
        for (int u = 0; u < W; ++u) o[u] = a[(u + W - 1) % W] - a[u] + bu[u] - b[u];
      }
      cv::dft(adj, fa, cv::DFT_COMPLEX_OUTPUT);
      for (int v = 0; v < H; ++v)
        for (int u = 0; u < W; ++u) {
          auto& A = fa.at<cv::Vec2d>(v, u);
          const auto& T = kty.at<cv::Vec2d>(v, u);
          const double den = d2.at<double>(v, u) + ratio * k2.at<double>(v, u);
          A = {(A[0] + ratio * T[0]) / den, (A[1] + ratio * T[1]) / den};
        }
      cv::idft(fa, x, cv::DFT_REAL_OUTPUT | cv::DFT_SCALE);
    }
    for (int y = 0; y < h; ++y)
      for (int xx = 0; xx < w; ++xx) rgb.at(xx, y, c) = static_cast<float>(std::clamp(x.at<double>(y + r, xx + r), 0.0, 1.0));
  });
  return rgb;
}

}  // namespace phasebench::baseline
