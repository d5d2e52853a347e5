#pragma once
// One channel laid out for frequency-domain deconvolution (wiener.cpp, hyper_laplacian.cpp).
#include <opencv2/core.hpp>

#include "phasebench/simulate/optics.h"

namespace phasebench::baseline {

enum class CanvasFill { zero, replicate };

struct FftCanvas {
  cv::Mat image;   // CV_64F, DFT-friendly size: the plane at (r, r) inside a reflected margin of r
  cv::Mat kernel;  // CV_64F, same size: the kernel centred at the origin (wrapped), so a product is a convolution without shift
};

// The margin of the kernel's radius r (reflect-101) keeps the circular product linear near the
// image's border; the rest of the canvas is zero, or repeats the border rows and columns
// (`replicate`: circular gradients there stay small instead of jumping back to zero).
inline FftCanvas fft_canvas(const cv::Mat& plane, const simulate::Kernel& k, CanvasFill fill) {
  const int r = k.size / 2;
  cv::Mat padded;
  cv::copyMakeBorder(plane, padded, r, r, r, r, cv::BORDER_REFLECT_101);
  const int W = cv::getOptimalDFTSize(padded.cols), H = cv::getOptimalDFTSize(padded.rows);
  FftCanvas c;
  if (fill == CanvasFill::zero) {
    c.image = cv::Mat::zeros(H, W, CV_64F);
    padded.convertTo(c.image(cv::Rect(0, 0, padded.cols, padded.rows)), CV_64F);
  } else {
    cv::Mat canvas;
    cv::copyMakeBorder(padded, canvas, 0, H - padded.rows, 0, W - padded.cols, cv::BORDER_REPLICATE);
    canvas.convertTo(c.image, CV_64F);
  }
  c.kernel = cv::Mat::zeros(H, W, CV_64F);
  for (int y = 0; y < k.size; ++y)
    for (int x = 0; x < k.size; ++x) c.kernel.at<double>((y - r + H) % H, (x - r + W) % W) = k.at(x, y);
  return c;
}

}  // namespace phasebench::baseline
