// The baselines' deconvolutions in-process (issue 16: every restoration method in the Google
// Benchmark suites): blind deconvolution (below), Wiener and the hyper-Laplacian solver on one 768x512 RGB image with the
// thesis-kowa PSF at Psi = 8 (one layer: the Table-2 case), and both told a Psi map layer by layer:
// a planes map (background and four rectangles, 5 layers) and a real furnished-place depth map
// (benchmark/data/place-kitchen-depth.exr, 1024x512, 93 occupied bins; the hyper-Laplacian keeps
// 32). The input is the Kodak texture blurred by the linear model, without mosaic or noise (the
// deconvolution's cost does not depend on them). PSFs are cached outside the timing, as the
// harness computes them in prepare_item.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "bench_texture.h"
#include "phasebench/core/image_io.h"
#include "phasebench/core/parallel.h"
#include "phasebench/core/rng.h"
#include "phasebench/methods/baseline/blind_deconvolution.h"
#include "phasebench/methods/baseline/hyper_laplacian.h"
#include "phasebench/methods/baseline/layered.h"
#include "phasebench/methods/baseline/wiener.h"
#include "phasebench/simulate/imaging.h"
#include "phasebench/simulate/psi_map.h"

using namespace phasebench;
using namespace phasebench::simulate;
using namespace phasebench::baseline;

using bench_data::texture;

namespace {
const CameraConfig& camera() { return bench_data::kowa_camera(); }
const Optics& optics() { return bench_data::kowa_optics(); }
PsfCache& psfs() {
  static PsfCache p(optics());
  return p;
}
struct Case {
  Image blurred;
  PsiMap map;
  PsiLayers layers;
};
// 0: uniform Psi = 8 (768x512); 1: planes (768x512); 2: the kitchen depth map (1024x512).
const Case& scene(int which, int max_layers) {
  static std::map<std::pair<int, int>, Case> cases;
  auto it = cases.find({which, max_layers});
  if (it != cases.end()) return it->second;
  Case c;
  if (which == 2) {
    const Image z = read_scalar_map(std::filesystem::path(PHASEBENCH_SOURCE_DIR) / "benchmark" / "data" / "place-kitchen-depth.exr", {"Z", "R"});
    c.map = psi_map_from_depth(optics(), z);
  } else {
    Image psi(768, 512, 1, which == 0 ? 8.0f : -3.0f);
    if (which == 1) {
      const int rects[4][5] = {{40, 60, 200, 160, 0}, {300, 50, 220, 200, 3}, {120, 280, 260, 180, 6}, {520, 260, 200, 220, 9}};
      for (const auto& r : rects)
        for (int y = r[1]; y < r[1] + r[3]; ++y)
          for (int x = r[0]; x < r[0] + r[2]; ++x) psi.at(x, y) = float(r[4]);
    }
    c.map = psi_map_from_psi(camera(), psi);
  }
  ImagingOptions io;
  io.model = BlurModel::Linear;
  c.blurred = form_coded_image(texture(c.map.width, c.map.height), c.map, psfs(), io);
  c.layers = psi_layers(c.map, max_layers);
  psfs().prepare(c.layers.bins);
  return cases.emplace(std::pair{which, max_layers}, std::move(c)).first->second;
}
const char* scene_name(int which) {
  static const char* n[3] = {"uniform Psi 8, 768x512", "planes, 768x512", "kitchen depth, 1024x512"};
  return n[which];
}
}  // namespace

// Wiener (0) or hyper-Laplacian (1) per layer of the scene's map; threads.
static void BM_PsiMapDeconvolution(benchmark::State& st) {
  set_thread_count(int(st.range(2)));
  const bool hl = st.range(0) == 1;
  const Case& c = scene(int(st.range(1)), hl ? 32 : 0);
  const Deconvolver d = hl ? Deconvolver([](const Image& rgb, const std::vector<Kernel>& k) { return hyper_laplacian_deconvolve(rgb, k); })
                           : Deconvolver([](const Image& rgb, const std::vector<Kernel>& k) { return wiener_deconvolve(rgb, k, 3.0 / 255, 30); });
  for (auto _ : st) benchmark::DoNotOptimize(deconvolve_by_psi_layers(c.blurred, c.layers, psfs(), d));
  st.counters["layers"] = double(c.layers.bins.size());
  st.counters["s_per_MP"] = benchmark::Counter(double(c.blurred.plane_size()) / 1e6, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  st.SetLabel(std::string(hl ? "hyper-Laplacian" : "Wiener") + ", " + scene_name(int(st.range(1))));
}
BENCHMARK(BM_PsiMapDeconvolution)
    ->ArgsProduct({{0, 1}, {0, 1, 2}, {1, 2}})
    ->ArgNames({"hl", "scene", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// Blind deconvolution (the thesis's Table-2 row [151]): a 768x512 image through the clear aperture at
// Psi = 8, kernels estimated per channel on the 320-px centre crop, then deconvolved; default options.
static void BM_BlindDeconvolution(benchmark::State& st) {
  static const Image blurred = [] {
    CameraConfig clear = load_camera("clear");
    static Optics o(clear);
    PsfCache p(o);
    ImagingOptions io;
    io.model = BlurModel::Linear;
    return form_coded_image(texture(768, 512), constant_psi_map(clear, 768, 512, 8.0), p, io);
  }();
  for (auto _ : st) benchmark::DoNotOptimize(blind_deconvolve(blurred));
  st.SetLabel("clear aperture, Psi 8, 768x512");
}
BENCHMARK(BM_BlindDeconvolution)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1)->Repetitions(3);
