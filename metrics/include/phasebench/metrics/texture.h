#pragma once
// Where an image has texture: the one definition every score that splits textured from textureless
// pixels uses (the leaderboard, the FCN evaluation, the render statistics). A pixel is textureless
// when the local standard deviation of its linear Rec. 709 luma over a 15 x 15 window (clipped at
// the borders) is below 0.004 (1 DN of the 8-bit scale, a third of the sensor's AWGN): there is no
// contrast for a restoration to sharpen or for depth from defocus to read blur from.
#include "phasebench/core/image.h"

namespace phasebench::metrics {

constexpr int kTextureWindowPx = 15;
constexpr double kTexturelessStd = 0.004;

// Linear Rec. 709 luma (0.2126 R + 0.7152 G + 0.0722 B) of linear RGB; one channel passes through.
Image linear_luma(const Image& rgb_linear);
// Standard deviation of the luma over a (2r+1)^2 box clipped at the image borders (integral images).
Image local_std(const Image& rgb_linear, int radius);
// 1 where textured, 0 where textureless (one channel, the image's size).
Image texture_mask(const Image& rgb_linear);

}  // namespace phasebench::metrics
