// Exports an imaging benchmark case for peer implementations (benchmark/peers/scipy_layers.py):
//   export_imaging_case DEPTH.exr OUT_DIR [--jitter 0.03]
// writes OUT_DIR/rgb.npy (float32 H x W x 3, the Kodak texture tiled, linear), bins.npy (int32 H x W,
// the Psi bin of each pixel for thesis-kowa), kernels.npy (float32 141 x 3 x K x K, each bin's
// per-channel unit-sum kernel zero-padded to the largest size K), linear.npy (our linear model's
// output, H x W x 3) and case.json (bins, sizes, our times).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "phasebench/core/atomic_file.h"
#include "phasebench/core/image_io.h"
#include "phasebench/core/npy.h"
#include "phasebench/core/rng.h"
#include "phasebench/simulate/imaging.h"
#include "phasebench/simulate/psi_map.h"

using namespace phasebench;
using namespace phasebench::simulate;
namespace fs = std::filesystem;

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: export_imaging_case DEPTH.exr OUT_DIR [--jitter F]\n");
    return 2;
  }
  const fs::path out = argv[2];
  double jitter = 0;
  if (argc >= 5 && std::string(argv[3]) == "--jitter") jitter = std::stod(argv[4]);
  fs::create_directories(out);
  const CameraConfig cam = load_camera("thesis-kowa");
  const Optics optics(cam);
  Image z = read_scalar_map(argv[1], {"Z", "R"});
  Rng rng(5);
  if (jitter > 0)
    for (float& v : z.data)
      if (v < 1e9f) v = float(v * std::exp(jitter * rng.normal()));
  const PsiMap map = psi_map_from_depth(optics, z);
  const Image tex = read_linear_rgb(fs::path(PHASEBENCH_SHARED_DATA) / "kodak" / "kodim05.png");
  Image rgb(z.width, z.height, 3);
  for (int c = 0; c < 3; ++c)
    for (int y = 0; y < z.height; ++y)
      for (int x = 0; x < z.width; ++x) rgb.at(x, y, c) = tex.at(reflect_index(x, tex.width), reflect_index(y, tex.height), c);
  const int W = z.width, H = z.height;
  std::vector<float> hwc(std::size_t(W) * H * 3);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x)
      for (int c = 0; c < 3; ++c) hwc[(std::size_t(y) * W + x) * 3 + c] = rgb.at(x, y, c);
  write_npy(out / "rgb.npy", make_npy(NpyType::F32, {H, W, 3}, hwc));
  std::vector<std::int32_t> bins(map.bin.begin(), map.bin.end());
  write_npy(out / "bins.npy", make_npy(NpyType::I32, {H, W}, bins));
  PsfCache psfs(optics);
  std::vector<int> all;
  for (int k = 0; k < cam.psi_count(); ++k) all.push_back(k);
  psfs.prepare(all);
  int K = 0;
  for (int b : all) K = std::max(K, 2 * psfs.radius(b) + 1);
  std::vector<float> ks(std::size_t(all.size()) * 3 * K * K, 0.0f);
  for (int b : all)
    for (int c = 0; c < 3; ++c) {
      const Kernel& k = psfs.kernels(b)[std::size_t(c)];
      const int o = (K - k.size) / 2;
      for (int y = 0; y < k.size; ++y)
        for (int x = 0; x < k.size; ++x)
          ks[((std::size_t(b) * 3 + c) * K + (y + o)) * K + (x + o)] = float(k.at(x, y));
    }
  write_npy(out / "kernels.npy", make_npy(NpyType::F32, {std::int64_t(all.size()), 3, K, K}, ks));
  ImagingOptions o;
  o.model = BlurModel::Linear;
  form_coded_image(rgb, map, psfs, o);  // warm the spectra, as the benchmark does
  const auto t0 = std::chrono::steady_clock::now();
  ImagingStats st;
  const Image lin = form_coded_image(rgb, map, psfs, o, &st);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x)
      for (int c = 0; c < 3; ++c) hwc[(std::size_t(y) * W + x) * 3 + c] = lin.at(x, y, c);
  write_npy(out / "linear.npy", make_npy(NpyType::F32, {H, W, 3}, hwc));
  write_text_atomic(out / "case.json", nlohmann::json{{"depth", argv[1]}, {"jitter", jitter}, {"width", W}, {"height", H},
                                                     {"occupied_bins", map.occupied_bins().size()}, {"kernel_px", K},
                                                     {"phasebench_linear_seconds", secs}, {"algorithm", st.algorithm},
                                                     {"tile_px", st.tile_px}}
                                               .dump(1) + "\n");
  std::printf("%s: %dx%d, %zu bins, ours %.3f s (%s)\n", out.c_str(), W, H, map.occupied_bins().size(), secs, st.algorithm.c_str());
  return 0;
}
