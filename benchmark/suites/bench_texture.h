#pragma once
// The benchmarks' test image: kodim05 from ../shared/data (or uniform noise where it is missing),
// tiled by reflection to any size, linear RGB. PHASEBENCH_SHARED_DATA is set by benchmark/CMakeLists.txt.
// Also the suites' camera: thesis-kowa and its Optics, built once per process.
#include <filesystem>

#include "phasebench/core/image_io.h"
#include "phasebench/core/rng.h"
#include "phasebench/simulate/camera.h"
#include "phasebench/simulate/imaging.h"
#include "phasebench/simulate/optics.h"

namespace phasebench::bench_data {

inline Image texture(int w, int h) {
  const std::filesystem::path kodak = std::filesystem::path(PHASEBENCH_SHARED_DATA) / "kodak" / "kodim05.png";
  Image src;
  if (std::filesystem::exists(kodak)) {
    src = read_linear_rgb(kodak);
  } else {
    src = Image(256, 256, 3);
    Rng rng(1);
    for (auto& v : src.data) v = float(rng.uniform());
  }
  Image out(w, h, 3);
  for (int c = 0; c < 3; ++c)
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        out.at(x, y, c) = src.at(simulate::reflect_index(x, src.width), simulate::reflect_index(y, src.height), c);
  return out;
}

inline const simulate::CameraConfig& kowa_camera() {
  static const simulate::CameraConfig c = simulate::load_camera("thesis-kowa");
  return c;
}

inline const simulate::Optics& kowa_optics() {
  static const simulate::Optics o(kowa_camera());
  return o;
}

}  // namespace phasebench::bench_data
