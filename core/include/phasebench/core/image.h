#pragma once
// The one image type of phasebench: planar float32, width x height x channels, with channel names.
// Conversions to file formats happen at the edges (image_io.h), never inside algorithms.
#include <cstddef>
#include <string>
#include <vector>

namespace phasebench {

struct Image {
  int width = 0;
  int height = 0;
  int channels = 0;
  std::vector<std::string> channel_names;  // e.g. {"R","G","B"} or {"Z"}; size == channels
  std::vector<float> data;                 // planar: data[(c*height + y)*width + x]

  Image() = default;
  Image(int w, int h, int c, float fill = 0.0f);
  Image(int w, int h, std::vector<std::string> names, float fill = 0.0f);

  std::size_t plane_size() const { return static_cast<std::size_t>(width) * height; }
  bool empty() const { return data.empty(); }
  float& at(int x, int y, int c = 0) { return data[(static_cast<std::size_t>(c) * height + y) * width + x]; }
  float at(int x, int y, int c = 0) const { return data[(static_cast<std::size_t>(c) * height + y) * width + x]; }
  float* plane(int c) { return data.data() + c * plane_size(); }
  const float* plane(int c) const { return data.data() + c * plane_size(); }

  // One channel as a single-channel image.
  Image channel(int c) const;
  // Index of a named channel, or -1.
  int find_channel(const std::string& name) const;
  bool same_shape(const Image& o) const { return width == o.width && height == o.height && channels == o.channels; }
};

// Default channel names for a count: 1 -> Y, 3 -> R,G,B, 4 -> R,G,B,A, else C0..Cn.
std::vector<std::string> default_channel_names(int channels);

// sRGB transfer function (IEC 61966-2-1), per value; inputs outside [0,1] are clamped first.
float srgb_to_linear(float v);
float linear_to_srgb(float v);
Image srgb_to_linear(const Image& img);
Image linear_to_srgb(const Image& img);

// Rec. 601 luma of an RGB image (the weights MATLAB's rgb2gray uses): 0.299 R + 0.587 G + 0.114 B.
Image luma(const Image& rgb);

// Rotations by multiples of 90 degrees (counter-clockwise), exact.
Image rotate90(const Image& img, int quarter_turns);
// A sub-rectangle copy; throws if out of bounds.
Image crop(const Image& img, int x0, int y0, int w, int h);

// Values that fail a test, with the first one in reading order (channel, then y, then x), for
// messages that tell the user which pixel to look at: "pixel (x, y) channel Z = nan".
struct PixelScan {
  std::size_t count = 0;
  int x = -1, y = -1, channel = -1;
  float value = 0;
  std::string first(const Image& img) const;  // "" when count == 0
};
// Values that are NaN or +-inf, over every channel.
PixelScan scan_non_finite(const Image& img);
// Values of one channel that are NaN or <= 0 (a depth map: +inf is allowed and means infinity).
PixelScan scan_invalid_depth(const Image& img, int channel = 0);

}  // namespace phasebench
