#include "phasebench/methods/baseline/wiener.h"

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "phasebench/core/error.h"
#include "phasebench/core/parallel.h"
#include "fft_canvas.h"

namespace phasebench::baseline {

Image wiener_deconvolve(const Image& rgb_in, const std::vector<simulate::Kernel>& psf, double sigma, double nsr_scale) {
  if (!(nsr_scale > 0)) throw UsageError("wiener_deconvolve: nsr_scale must be positive");
  if (int(psf.size()) < rgb_in.channels) throw Error("wiener_deconvolve: one PSF per channel is needed");
  Image rgb = rgb_in;
  // Channels are independent and write their own planes: in parallel (inside a parallel region, e.g.
  // the layers of layered.cpp, this runs on the calling thread).
  parallel_for(rgb.channels, [&](int c) {
    const simulate::Kernel& k = psf[std::size_t(c)];
    const int r = k.size / 2, w = rgb.width, h = rgb.height;
    cv::Mat img(h, w, CV_32F, rgb.plane(c));
    const FftCanvas fc = fft_canvas(img, k, CanvasFill::zero);
    const int W = fc.image.cols, H = fc.image.rows;
    const cv::Mat &canvas = fc.image, &kern = fc.kernel;
    // Signal spectrum: natural images fall as 1/f^2 (f in cycles per pixel, f0 the floor at the
    // lowest frequencies), scaled so its mean equals the channel's variance; noise is white. So the
    // noise-to-signal ratio grows with f^2 instead of being one constant (a white-signal model
    // under-regularises the high frequencies, where the blur leaves only noise).
    cv::Scalar mu, sd;
    cv::meanStdDev(img, mu, sd);
    constexpr double f0 = 0.01;
    auto freq2 = [&](int x, int y) {
      const double fx = double(x <= W / 2 ? x : x - W) / W, fy = double(y <= H / 2 ? y : y - H) / H;
      return fx * fx + fy * fy;
    };
    double mean_shape = 0;
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) mean_shape += 1.0 / (freq2(x, y) + f0 * f0);
    mean_shape /= double(W) * H;
    const double amplitude = std::max(1e-12, sd[0] * sd[0]) / mean_shape;  // S(f) = amplitude / (f^2 + f0^2)
    cv::Mat fy, fh;
    cv::dft(canvas, fy, cv::DFT_COMPLEX_OUTPUT);
    cv::dft(kern, fh, cv::DFT_COMPLEX_OUTPUT);
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        auto& Y = fy.at<cv::Vec2d>(y, x);
        const auto& Hk = fh.at<cv::Vec2d>(y, x);
        const double nsr = nsr_scale * std::max(1e-12, sigma * sigma) * (freq2(x, y) + f0 * f0) / amplitude;
        const double den = Hk[0] * Hk[0] + Hk[1] * Hk[1] + nsr;
        const double re = (Hk[0] * Y[0] + Hk[1] * Y[1]) / den, im = (Hk[0] * Y[1] - Hk[1] * Y[0]) / den;
        Y = {re, im};
      }
    cv::Mat out;
    cv::idft(fy, out, cv::DFT_REAL_OUTPUT | cv::DFT_SCALE);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) rgb.at(x, y, c) = static_cast<float>(std::clamp(out.at<double>(y + r, x + r), 0.0, 1.0));
  });
  return rgb;
}

}  // namespace phasebench::baseline
