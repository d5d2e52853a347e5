#pragma once
// Wiener deconvolution (the classical non-blind baseline): per channel, X = conj(H) Y / (|H|^2 + NSR(f))
// with NSR(f) = sigma^2 / S(f), white noise and a natural-image signal spectrum S(f) = A / (f^2 + f0^2)
// whose mean is the channel's variance, times `nsr_scale`: 1 is the model alone; demosaic errors, PSF
// mismatch and the sRGB scoring's weight on dark noise call for more (wiener-psi's default was chosen
// on the natural-image training sets, never on Kodak; generalised cross-validation picks the smallest
// scale here, because demosaicing low-passes the noise it assumes white). The image is padded by reflection
// (reflect-101) by the kernel radius, so the product of transforms is a linear convolution where it
// is read; the result is clamped to [0, 1].
#include <vector>

#include "phasebench/core/image.h"
#include "phasebench/simulate/optics.h"

namespace phasebench::baseline {

// `psf[c]` deconvolves channel c of `rgb` (linear); noise_sigma in the image's units.
Image wiener_deconvolve(const Image& rgb, const std::vector<simulate::Kernel>& psf, double noise_sigma, double nsr_scale = 1.0);

}  // namespace phasebench::baseline
