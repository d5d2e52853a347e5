#include "phasebench/metrics/texture.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace phasebench::metrics {

Image linear_luma(const Image& rgb) {
  Image y(rgb.width, rgb.height, {"Y"});
  for (int i = 0; i < rgb.height; ++i)
    for (int j = 0; j < rgb.width; ++j)
      y.at(j, i) = rgb.channels >= 3 ? float(0.2126 * rgb.at(j, i, 0) + 0.7152 * rgb.at(j, i, 1) + 0.0722 * rgb.at(j, i, 2)) : rgb.at(j, i, 0);
  return y;
}

Image local_std(const Image& rgb, int r) {
  const int W = rgb.width, H = rgb.height;
  const Image yl = linear_luma(rgb);
  std::vector<double> s1(std::size_t(W + 1) * std::size_t(H + 1), 0), s2(s1.size(), 0);
  for (int i = 0; i < H; ++i)
    for (int j = 0; j < W; ++j) {
      const std::size_t a = std::size_t(i + 1) * (W + 1) + j + 1;
      const double v = yl.at(j, i);
      s1[a] = v + s1[a - 1] + s1[a - W - 1] - s1[a - W - 2];
      s2[a] = v * v + s2[a - 1] + s2[a - W - 1] - s2[a - W - 2];
    }
  Image out(W, H, {"std"});
  for (int i = 0; i < H; ++i)
    for (int j = 0; j < W; ++j) {
      const int y0 = std::max(0, i - r), y1 = std::min(H, i + r + 1), x0 = std::max(0, j - r), x1 = std::min(W, j + r + 1);
      auto box = [&](const std::vector<double>& s) {
        return s[std::size_t(y1) * (W + 1) + x1] - s[std::size_t(y0) * (W + 1) + x1] - s[std::size_t(y1) * (W + 1) + x0] +
               s[std::size_t(y0) * (W + 1) + x0];
      };
      const double n = double(y1 - y0) * (x1 - x0), m = box(s1) / n;
      out.at(j, i) = float(std::sqrt(std::max(0.0, box(s2) / n - m * m)));
    }
  return out;
}

Image texture_mask(const Image& rgb) {
  Image m = local_std(rgb, kTextureWindowPx / 2);
  for (float& v : m.data) v = v >= kTexturelessStd ? 1.0f : 0.0f;
  m.channel_names = {"textured"};
  return m;
}

}  // namespace phasebench::metrics
