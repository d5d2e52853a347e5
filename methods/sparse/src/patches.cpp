#include "phasebench/methods/sparse/patches.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "phasebench/core/error.h"

namespace phasebench::sparse {

namespace {
std::vector<int> axis_origins(int n, int patch, int stride) {
  std::vector<int> v;
  for (int o = 0; o + patch <= n; o += stride) v.push_back(o);
  if (v.back() + patch < n) v.push_back(n - patch);
  return v;
}
}  // namespace

Origins patch_grid(int width, int height, int patch, int stride) {
  if (patch < 1 || stride < 1) throw UsageError("patch_grid: patch and stride must be >= 1");
  if (width < patch || height < patch)
    throw UsageError("image " + std::to_string(width) + "x" + std::to_string(height) + " is smaller than one " +
                     std::to_string(patch) + "x" + std::to_string(patch) + " patch");
  Origins o;
  for (int y : axis_origins(height, patch, stride))
    for (int x : axis_origins(width, patch, stride)) o.push_back({x, y});
  return o;
}

Origins origins_of_phase(const Origins& all, int phase) {
  Origins o;
  for (const auto& xy : all)
    if ((xy.first % 2) + 2 * (xy.second % 2) == phase) o.push_back(xy);
  return o;
}

Eigen::MatrixXd extract_patches(const Image& img, const Origins& origins, int patch) {
  const int pp = patch * patch;
  Eigen::MatrixXd m(img.channels * pp, static_cast<Eigen::Index>(origins.size()));
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < origins.size(); ++i) {
    const auto [x0, y0] = origins[i];
    for (int c = 0; c < img.channels; ++c)
      for (int y = 0; y < patch; ++y)
        for (int x = 0; x < patch; ++x) m((c * patch + y) * patch + x, Eigen::Index(i)) = img.at(x0 + x, y0 + y, c);
  }
  return m;
}

Eigen::MatrixXd remove_channel_dc(Eigen::MatrixXd& p, int channels) {
  const Eigen::Index per = p.rows() / channels;
  Eigen::MatrixXd dc(channels, p.cols());
  for (int c = 0; c < channels; ++c) {
    auto block = p.middleRows(c * per, per);
    dc.row(c) = block.colwise().mean();
    block.rowwise() -= dc.row(c);
  }
  return dc;
}

std::vector<float> patch_window(int patch, double sigma_px) {
  if (patch < 1) throw UsageError("patch_window: patch must be >= 1");
  if (!std::isfinite(sigma_px) || sigma_px < 0) throw UsageError("patch_window: sigma must be finite and >= 0");
  std::vector<float> w(std::size_t(patch) * patch, 1.0f);
  if (sigma_px == 0) return w;
  const double c = 0.5 * (patch - 1);
  for (int y = 0; y < patch; ++y)
    for (int x = 0; x < patch; ++x)
      // Floored so that a pixel only a patch's corner covers (the image's corners) keeps a weight.
      w[std::size_t(y) * patch + x] =
          float(std::max(1e-6, std::exp(-((x - c) * (x - c) + (y - c) * (y - c)) / (2 * sigma_px * sigma_px))));
  return w;
}

void accumulate_patches(Image& sum, Image& weight, const Eigen::MatrixXd& p, const Origins& origins, int patch,
                        const std::vector<float>& window) {
  if (!window.empty() && window.size() != std::size_t(patch) * patch) throw Error("accumulate_patches: window of the wrong size");
  for_patch_rows_in_bands(sum.height, origins, patch, [&](std::size_t i, int y) {
    const auto [x0, y0] = origins[i];
    for (int x = 0; x < patch; ++x) {
      const float w = window.empty() ? 1.0f : window[std::size_t(y) * patch + x];
      for (int c = 0; c < sum.channels; ++c)
        sum.at(x0 + x, y0 + y, c) += w * static_cast<float>(p((c * patch + y) * patch + x, Eigen::Index(i)));
      weight.at(x0 + x, y0 + y) += w;
    }
  });
}

Image average_patches(const Image& sum, const Image& weight) {
  Image out = sum;
  for (int c = 0; c < sum.channels; ++c)
    for (std::size_t i = 0; i < sum.plane_size(); ++i)
      out.plane(c)[i] = weight.data[i] > 0 ? sum.plane(c)[i] / weight.data[i] : 0.0f;
  return out;
}

}  // namespace phasebench::sparse
