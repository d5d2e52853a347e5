#pragma once
// Wiener deconvolution (the classical non-blind baseline): per channel, X = conj(H) Y / (|H|^2 + NSR)
// with NSR = sigma^2 / var(channel) (white signal, white noise). The image is padded by reflection
// (reflect-101) by the kernel radius, so the product of transforms is a linear convolution where it
// is read; the result is clamped to [0, 1].
#include <vector>

#include "phasebench/core/image.h"
#include "phasebench/simulate/optics.h"

namespace phasebench::baseline {

// `psf[c]` deconvolves channel c of `rgb` (linear); noise_sigma in the image's units.
Image wiener_deconvolve(const Image& rgb, const std::vector<simulate::Kernel>& psf, double noise_sigma);

}  // namespace phasebench::baseline
