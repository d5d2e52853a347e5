#pragma once
// Image patches as column vectors, and their overlap-averaged reassembly. A patch of side p over C
// channels is stored channel-major then row-major: v[(c * p + y) * p + x].
#include <Eigen/Dense>
#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

#include "phasebench/core/image.h"

namespace phasebench::sparse {

using Origins = std::vector<std::pair<int, int>>;  // (x0, y0) of each patch's top-left pixel

// Origins 0, s, 2s, ... along each axis plus, when the image side is not covered, one flush with the
// far edge, so every pixel lies in at least one patch. Throws if the image is smaller than the patch.
Origins patch_grid(int width, int height, int patch, int stride);

// The origins whose CFA phase (x0 % 2) + 2 (y0 % 2) is `phase`, in their order: patches of one
// phase share one Bayer dictionary.
Origins origins_of_phase(const Origins& all, int phase);

Eigen::MatrixXd extract_patches(const Image& img, const Origins& origins, int patch);

// Per-channel mean of each patch, removed in place; returns the means (channels x N).
Eigen::MatrixXd remove_channel_dc(Eigen::MatrixXd& patches, int channels);

// Aggregation weights over a patch's pixels (p * p, row-major): sigma_px 0 gives every pixel weight 1
// (plain overlap averaging); sigma_px > 0 a Gaussian centred on the patch, exp(-r^2 / (2 sigma^2)),
// 1 at the centre. A restored patch is least reliable at its border, where the blur brings in
// content from outside it, so its centre counts more. Throws if sigma_px is negative or not finite.
std::vector<float> patch_window(int patch, double sigma_px);

// add(i, y) for every patch i and every row y (0 ... patch - 1) of it that falls in the image's
// `height` rows, over the OpenMP threads in bands of rows: a thread owns a band and visits the
// patches in their order, so every pixel gets its patches' additions in the same order (the same
// bytes) at any thread count, while overlapping patches never write one pixel from two threads.
template <class AddRow>
void for_patch_rows_in_bands(int height, const Origins& origins, int patch, AddRow&& add) {
  const int bands = std::max(1, std::min(height, 16));
#pragma omp parallel for schedule(dynamic, 1)
  for (int b = 0; b < bands; ++b) {
    const int r0 = int(std::int64_t(b) * height / bands), r1 = int(std::int64_t(b + 1) * height / bands);
    for (std::size_t i = 0; i < origins.size(); ++i) {
      const int y0 = origins[i].second;
      if (y0 >= r1 || y0 + patch <= r0) continue;
      for (int y = std::max(0, r0 - y0); y < std::min(patch, r1 - y0); ++y) add(i, y);
    }
  }
}

// Adds patches into `sum` and counts into `weight` (both W x H; `weight` one channel), each pixel
// of a patch weighted by `window` (patch_window; empty: weight 1).
void accumulate_patches(Image& sum, Image& weight, const Eigen::MatrixXd& patches, const Origins& origins, int patch,
                        const std::vector<float>& window = {});
// sum / weight per pixel (pixels with zero weight stay 0).
Image average_patches(const Image& sum, const Image& weight);

}  // namespace phasebench::sparse
