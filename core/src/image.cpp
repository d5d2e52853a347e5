#include "phasebench/core/image.h"

#include <algorithm>
#include <cmath>

#include "phasebench/core/error.h"

namespace phasebench {

Image::Image(int w, int h, int c, float fill) : Image(w, h, default_channel_names(c), fill) {}

Image::Image(int w, int h, std::vector<std::string> names, float fill)
    : width(w), height(h), channels(static_cast<int>(names.size())), channel_names(std::move(names)) {
  if (w <= 0 || h <= 0 || channels <= 0)
    throw Error("Image: width, height and channels must be positive (got " + std::to_string(w) + "x" +
                std::to_string(h) + "x" + std::to_string(channels) + ")");
  data.assign(plane_size() * channels, fill);
}

std::vector<std::string> default_channel_names(int channels) {
  if (channels == 1) return {"Y"};
  if (channels == 3) return {"R", "G", "B"};
  if (channels == 4) return {"R", "G", "B", "A"};
  std::vector<std::string> n;
  for (int c = 0; c < channels; ++c) n.push_back("C" + std::to_string(c));
  return n;
}

Image Image::channel(int c) const {
  if (c < 0 || c >= channels) throw Error("Image::channel: index " + std::to_string(c) + " out of range");
  Image out(width, height, std::vector<std::string>{channel_names[c]});
  std::copy(plane(c), plane(c) + plane_size(), out.data.begin());
  return out;
}

int Image::find_channel(const std::string& name) const {
  for (int c = 0; c < channels; ++c)
    if (channel_names[c] == name) return c;
  return -1;
}

float srgb_to_linear(float v) {
  v = std::clamp(v, 0.0f, 1.0f);
  return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
}

float linear_to_srgb(float v) {
  v = std::clamp(v, 0.0f, 1.0f);
  return v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
}

Image srgb_to_linear(const Image& img) {
  Image out = img;
  for (auto& v : out.data) v = srgb_to_linear(v);
  return out;
}

Image linear_to_srgb(const Image& img) {
  Image out = img;
  for (auto& v : out.data) v = linear_to_srgb(v);
  return out;
}

Image luma(const Image& rgb) {
  if (rgb.channels != 3) throw Error("luma: expected 3 channels, got " + std::to_string(rgb.channels));
  Image y(rgb.width, rgb.height, std::vector<std::string>{"Y"});
  const float *r = rgb.plane(0), *g = rgb.plane(1), *b = rgb.plane(2);
  for (std::size_t i = 0; i < rgb.plane_size(); ++i) y.data[i] = 0.299f * r[i] + 0.587f * g[i] + 0.114f * b[i];
  return y;
}

Image rotate90(const Image& img, int quarter_turns) {
  int q = ((quarter_turns % 4) + 4) % 4;
  if (q == 0) return img;
  const bool swap = q % 2 == 1;
  Image out(swap ? img.height : img.width, swap ? img.width : img.height, img.channel_names);
  for (int c = 0; c < img.channels; ++c)
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x) {
        int nx, ny;  // counter-clockwise rotation of the pixel grid
        if (q == 1) { nx = y; ny = img.width - 1 - x; }
        else if (q == 2) { nx = img.width - 1 - x; ny = img.height - 1 - y; }
        else { nx = img.height - 1 - y; ny = x; }
        out.at(nx, ny, c) = img.at(x, y, c);
      }
  return out;
}

Image crop(const Image& img, int x0, int y0, int w, int h) {
  if (x0 < 0 || y0 < 0 || w <= 0 || h <= 0 || x0 + w > img.width || y0 + h > img.height)
    throw Error("crop: rectangle out of bounds");
  Image out(w, h, img.channel_names);
  for (int c = 0; c < img.channels; ++c)
    for (int y = 0; y < h; ++y) {
      const float* src = img.plane(c) + std::size_t(y0 + y) * img.width + x0;
      std::copy(src, src + w, out.plane(c) + std::size_t(y) * w);
    }
  return out;
}

namespace {
template <class Bad>
PixelScan scan(const Image& img, int c0, int c1, Bad bad) {
  PixelScan s;
  for (int c = c0; c < c1; ++c) {
    const float* p = img.plane(c);
    for (std::size_t i = 0; i < img.plane_size(); ++i)
      if (bad(p[i])) {
        if (s.count++ == 0) s.x = int(i % std::size_t(img.width)), s.y = int(i / std::size_t(img.width)), s.channel = c, s.value = p[i];
      }
  }
  return s;
}
}  // namespace

std::string PixelScan::first(const Image& img) const {
  if (count == 0) return "";
  std::string v = std::isnan(value) ? "nan" : std::isinf(value) ? (value > 0 ? "inf" : "-inf") : std::to_string(value);
  const std::string name = channel >= 0 && channel < int(img.channel_names.size()) ? img.channel_names[channel] : std::to_string(channel);
  return "pixel (" + std::to_string(x) + ", " + std::to_string(y) + ") channel " + name + " = " + v;
}

PixelScan scan_non_finite(const Image& img) {
  return scan(img, 0, img.channels, [](float v) { return !std::isfinite(v); });
}

PixelScan scan_invalid_depth(const Image& img, int channel) {
  if (channel < 0 || channel >= img.channels) throw Error("scan_invalid_depth: no channel " + std::to_string(channel));
  return scan(img, channel, channel + 1, [](float v) { return !(v > 0); });
}

}  // namespace phasebench
