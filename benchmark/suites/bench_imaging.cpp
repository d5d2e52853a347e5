// Coded image formation on a 1024x512 frame with a realistic depth map (floor ramp, back wall, sky,
// three objects: ~55 occupied Psi bins of thesis-kowa), linear and occlusion models, against the
// plain way (all 141 bins convolved over the full frame). PSFs are cached across iterations, as a
// dataset build reuses them; BM_CodedImageCold includes computing them.
#include <benchmark/benchmark.h>

#include <cmath>
#include <filesystem>

#include <fftw3.h>
#include <mutex>

#include "bench_texture.h"
#include "phasebench/core/image_io.h"
#include "phasebench/core/parallel.h"
#include "phasebench/core/rng.h"
#include "phasebench/simulate/imaging.h"
#include "phasebench/simulate/psi_map.h"
#include "phasebench/simulate/sensor.h"

using namespace phasebench;
using namespace phasebench::simulate;

using bench_data::texture;

namespace {
const CameraConfig& camera() { return bench_data::kowa_camera(); }
const Optics& optics() { return bench_data::kowa_optics(); }
// Psi map: sky (top fifth, background), back wall at Psi -3, floor ramp from Psi 1 at the horizon
// to 6 at the bottom, and three objects in front (a disc at 9, a box at 4.5, a box at -1.5).
PsiMap scene_psi(int w, int h) {
  Image psi(w, h, 1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double p = y < h / 5 ? -4.0 : -3.0;
      if (y >= h / 2) p = 1.0 + 5.0 * double(y - h / 2) / double(h - 1 - h / 2);
      if (x > w * 0.62 && x < w * 0.8 && y > h * 0.15 && y < h * 0.6) p = -1.5;
      if (x > w * 0.4 && x < w * 0.55 && y > h * 0.35 && y < h * 0.8) p = 4.5;
      const double dx = x - w * 0.2, dy = y - h * 0.55;
      if (dx * dx + dy * dy < (h * 0.18) * (h * 0.18)) p = 9.0;
      psi.at(x, y) = float(p);
    }
  return psi_map_from_psi(camera(), psi);
}
struct Scene {
  Image rgb = texture(1024, 512);
  PsiMap map = scene_psi(1024, 512);
};
const Scene& scene() {
  static Scene s;
  return s;
}
// Real depth maps, 1024x512 Blender scenes (benchmark/data/*-depth.exr, rendered by
// `phasebench render --preset tauagent`), thesis-kowa, the Kodak texture: 0 and 1 the earlier
// object-over-backdrop scenes (51-52 occupied Psi bins); 3 and 4 the furnished places of issue 14
// (a yard with displaced ground, 136 bins; a kitchen, 93 bins). Scene 2 is the outdoor map 0 with a
// 3 % per-pixel depth jitter (surface relief below a pixel's footprint): its bins are scattered over
// the whole frame, the case where one transform per bin over the frame is the plain approach's cost.
std::string scene_name(int which) {
  static const char* n[5] = {"outdoor", "indoor", "outdoor jittered", "yard (place)", "kitchen (place)"};
  return n[which];
}
struct RealScene {
  Image rgb;
  PsiMap map;
};
const RealScene& real_scene(int which) {
  static RealScene s[5];
  static std::once_flag once[5];
  std::call_once(once[which], [which] {
    static const char* names[5] = {"render-outdoor", "render-indoor", "render-outdoor", "place-yard", "place-kitchen"};
    const std::filesystem::path f = std::filesystem::path(PHASEBENCH_SOURCE_DIR) / "benchmark" / "data" /
                                    (std::string(names[which]) + "-depth.exr");
    Image z = read_scalar_map(f, {"Z", "R"});
    if (which == 2) {
      Rng rng(5);
      for (float& v : z.data)
        if (v < 1e9f) v = float(v * std::exp(0.03 * rng.normal()));
    }
    s[which].rgb = texture(z.width, z.height);
    s[which].map = psi_map_from_depth(optics(), z);
  });
  return s[which];
}
// The outdoor map and the texture resampled (nearest) to `mp` megapixels, 2:1.
RealScene resampled_outdoor(double mp) {
  const RealScene& base = real_scene(0);
  const int w = int(std::lround(std::sqrt(mp * 1e6 * 2))), h = w / 2;
  Image psi(w, h, {"Psi"});
  const Image bp = psi_image(camera(), base.map);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) psi.at(x, y) = bp.at(x * bp.width / w, y * bp.height / h);
  return {texture(w, h), psi_map_from_psi(camera(), psi)};
}

}  // namespace

// One FFTW r2c transform (single precision, FFTW_ESTIMATE, as simulate/fft.cpp plans them) of an
// nx x ny frame, repeated on the same buffers (hot cache): the throughput the imaging paths are
// compared with in the README (GFLOP/s counting 2.5 N log2 N).
static void BM_FftR2c(benchmark::State& st) {
  const int nx = int(st.range(0)), ny = int(st.range(1));
  float* re = fftwf_alloc_real(std::size_t(nx) * ny);
  fftwf_complex* sp = fftwf_alloc_complex(std::size_t(nx / 2 + 1) * ny);
  for (std::size_t i = 0; i < std::size_t(nx) * ny; ++i) re[i] = float(i % 7);
  const fftwf_plan plan = fftwf_plan_dft_r2c_2d(ny, nx, re, sp, FFTW_ESTIMATE);
  for (auto _ : st) {
    fftwf_execute(plan);
    benchmark::ClobberMemory();
  }
  const double n = double(nx) * ny;
  st.counters["GFLOP/s"] = benchmark::Counter(2.5 * n * std::log2(n) * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
  fftwf_destroy_plan(plan);
  fftwf_free(sp);
  fftwf_free(re);
}
BENCHMARK(BM_FftR2c)->Args({512, 512})->Args({640, 640})->Args({1152, 640})->Unit(benchmark::kMillisecond)->UseRealTime();

// Real depth: model (0 linear, 1 occlusion), algorithm (0 auto, 1 layers, 2 tiles), threads, scene
// (0 outdoor, 1 indoor). PSFs and the kernels' spectra are cached across iterations (a dataset build
// reuses them); the first call, outside the timing, fills them.
static void BM_RealDepth(benchmark::State& st) {
  set_thread_count(int(st.range(2)));
  const RealScene& sc = real_scene(int(st.range(3)));
  PsfCache psfs(optics());
  ImagingOptions opt;
  opt.model = st.range(0) ? BlurModel::Occlusion : BlurModel::Linear;
  opt.algorithm = st.range(1) == 0 ? ImagingAlgorithm::Auto : st.range(1) == 1 ? ImagingAlgorithm::Layers : ImagingAlgorithm::Tiles;
  ImagingStats stats;
  form_coded_image(sc.rgb, sc.map, psfs, opt, &stats);
  for (auto _ : st) benchmark::DoNotOptimize(form_coded_image(sc.rgb, sc.map, psfs, opt, &stats));
  st.counters["bins"] = stats.occupied_bins;
  st.counters["tile_px"] = stats.tile_px;
  st.counters["transforms"] = double(stats.tile_transforms);
  st.SetLabel(to_string(opt.model) + ", " + stats.algorithm + ", " + scene_name(int(st.range(3))));
}
BENCHMARK(BM_RealDepth)->ArgsProduct({{0, 1}, {0, 1, 2}, {1, 2}, {0, 1, 2, 3, 4}})->ArgNames({"occlusion", "algorithm", "threads", "scene"})
    ->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(0.5);

// The linear model through the low-rank PSF basis (psf_basis.h): tolerance 10^-digits on every
// bin's kernel (L1), quantised or continuous Psi, on the same real depth maps. The basis and its
// spectra are built by the first call, outside the timing (once per camera and image size in a build).
static void BM_RealDepthLowRank(benchmark::State& st) {
  set_thread_count(int(st.range(2)));
  const RealScene& sc = real_scene(int(st.range(3)));
  static PsfCache psfs(optics());  // the basis is built once for all cases
  ImagingOptions opt;
  opt.model = BlurModel::Linear;
  opt.lowrank_tolerance = std::pow(10.0, -double(st.range(0)));
  opt.continuous_psi = st.range(1) != 0;
  ImagingStats stats;
  form_coded_image(sc.rgb, sc.map, psfs, opt, &stats);
  for (auto _ : st) benchmark::DoNotOptimize(form_coded_image(sc.rgb, sc.map, psfs, opt, &stats));
  st.counters["components"] = stats.lowrank_components;
  st.counters["bound"] = stats.lowrank_bound;
  st.SetLabel(std::string(opt.continuous_psi ? "continuous" : "bins") + ", " + scene_name(int(st.range(3))));
}
BENCHMARK(BM_RealDepthLowRank)->ArgsProduct({{3, 4, 5}, {0, 1}, {1, 2}, {0, 1, 2, 3, 4}})
    ->ArgNames({"tolerance_digits", "continuous", "threads", "scene"})->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(0.5);

// The grouped occlusion model (ImagingOptions::occlusion_group_bins = G; G = 1 is the exact model)
// on the real depth maps, with its error beside its time: against the exact occlusion model, the
// largest difference over the peak (max_err) and the RMS difference as a share of the linear
// model's RMS difference from the exact one (missed: 0 = the exact model, 1 = no better than linear).
static void BM_RealDepthGrouped(benchmark::State& st) {
  set_thread_count(int(st.range(1)));
  const int which = int(st.range(2));
  const RealScene& sc = real_scene(which);
  struct Truth {
    Image exact, linear;
  };
  static Truth truth[5];
  static std::once_flag once[5];
  std::call_once(once[which], [&] {
    PsfCache cache(optics());
    ImagingOptions o;
    truth[which].exact = form_coded_image(sc.rgb, sc.map, cache, o);
    o.model = BlurModel::Linear;
    truth[which].linear = form_coded_image(sc.rgb, sc.map, cache, o);
  });
  PsfCache psfs(optics());  // its own, as BM_RealDepth: the spectra cache holds this case's tile size
  ImagingOptions opt;
  opt.occlusion_group_bins = int(st.range(0));
  ImagingStats stats;
  const Image got = form_coded_image(sc.rgb, sc.map, psfs, opt, &stats);
  for (auto _ : st) benchmark::DoNotOptimize(form_coded_image(sc.rgb, sc.map, psfs, opt, &stats));
  double worst = 0, peak = 0, se = 0, sl = 0;
  const Truth& t = truth[which];
  for (std::size_t i = 0; i < got.data.size(); ++i) {
    const double d = double(got.data[i]) - t.exact.data[i], l = double(t.linear.data[i]) - t.exact.data[i];
    worst = std::max(worst, std::fabs(d));
    peak = std::max(peak, double(std::fabs(sc.rgb.data[i])));
    se += d * d;
    sl += l * l;
  }
  st.counters["max_err"] = worst / peak;
  st.counters["missed"] = sl > 0 ? std::sqrt(se / sl) : 0.0;
  st.counters["transforms"] = double(stats.tile_transforms);
  st.counters["tile_px"] = stats.tile_px;
  st.counters["scattered"] = double(stats.scattered_pixels);
  st.SetLabel("group " + std::to_string(opt.occlusion_group_bins) + ", " + stats.algorithm + ", " + scene_name(which));
}
BENCHMARK(BM_RealDepthGrouped)->ArgsProduct({{1, 2, 5, 10, 20, 1000}, {1, 2}, {0, 1, 2, 3, 4}})
    ->ArgNames({"group_bins", "threads", "scene"})->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(0.5);

// Time against image size (0.25-4 MP): the outdoor depth map and texture resampled (nearest) to the
// size; model 0 linear, 1 occlusion (automatic algorithm), 2 linear through the low-rank basis (1e-4); 2 threads.
static void BM_RealDepthSize(benchmark::State& st) {
  set_thread_count(2);
  const RealScene sc = resampled_outdoor(double(st.range(1)) / 4.0);
  const Image& rgb = sc.rgb;
  const PsiMap& m = sc.map;
  static PsfCache psfs(optics());  // PSFs and the low-rank basis shared by the sizes (spectra are per size)
  ImagingOptions opt;
  opt.model = st.range(0) == 1 ? BlurModel::Occlusion : BlurModel::Linear;
  if (st.range(0) == 2) opt.lowrank_tolerance = 1e-4;
  ImagingStats stats;
  form_coded_image(rgb, m, psfs, opt, &stats);
  for (auto _ : st) benchmark::DoNotOptimize(form_coded_image(rgb, m, psfs, opt, &stats));
  st.counters["megapixels"] = double(rgb.width) * rgb.height / 1e6;
  st.counters["bins"] = stats.occupied_bins;
  st.counters["tile_px"] = stats.tile_px;
  st.SetLabel(to_string(opt.model) + ", " + stats.algorithm);
}
BENCHMARK(BM_RealDepthSize)->ArgsProduct({{0, 1, 2}, {1, 2, 4, 8, 16}})->ArgNames({"model", "quarter_mp"})
    ->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(0.5);

// The low-rank path's layout (issue 19): tile side (0: the cost model's choice, 1: the whole frame,
// else the side in pixels) against threads and image size (the outdoor map resampled as in
// BM_RealDepthSize), 1e-4, quantised Psi.
static void BM_LowRankLayout(benchmark::State& st) {
  set_thread_count(int(st.range(1)));
  const RealScene sc = resampled_outdoor(double(st.range(2)) / 4.0);
  const Image& rgb = sc.rgb;
  const PsiMap& m = sc.map;
  static PsfCache psfs(optics());
  ImagingOptions opt;
  opt.model = BlurModel::Linear;
  opt.lowrank_tolerance = 1e-4;
  opt.tile_px = st.range(0) == 1 ? 1 << 20 : int(st.range(0));
  ImagingStats stats;
  form_coded_image(rgb, m, psfs, opt, &stats);
  for (auto _ : st) benchmark::DoNotOptimize(form_coded_image(rgb, m, psfs, opt, &stats));
  st.counters["megapixels"] = double(rgb.width) * rgb.height / 1e6;
  st.counters["tile_px"] = stats.tile_px;
  st.counters["tiles"] = stats.tiles;
}
BENCHMARK(BM_LowRankLayout)->ArgsProduct({{0, 1, 128, 192, 256, 384, 512}, {1, 2}, {2, 4, 16}})
    ->ArgNames({"tile", "threads", "quarter_mp"})->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(0.5);

static void BM_CodedImage(benchmark::State& st) {
  set_thread_count(int(st.range(1)));
  PsfCache psfs(optics());
  ImagingOptions opt;
  opt.model = st.range(0) ? BlurModel::Occlusion : BlurModel::Linear;
  ImagingStats stats;
  form_coded_image(scene().rgb, scene().map, psfs, opt, &stats);  // warm PSFs and FFT plans
  for (auto _ : st) benchmark::DoNotOptimize(form_coded_image(scene().rgb, scene().map, psfs, opt, &stats));
  st.counters["bins"] = stats.occupied_bins;
  st.counters["fft_layers"] = stats.fft_layers;
  st.counters["direct_layers"] = stats.direct_layers;
  st.SetLabel(to_string(opt.model));
}
BENCHMARK(BM_CodedImage)->ArgsProduct({{0, 1}, {1, 2}})->ArgNames({"occlusion", "threads"})
    ->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(1.0);

static void BM_CodedImageCold(benchmark::State& st) {
  set_thread_count(2);
  ImagingOptions opt;
  opt.model = st.range(0) ? BlurModel::Occlusion : BlurModel::Linear;
  for (auto _ : st) {
    PsfCache psfs(optics());
    benchmark::DoNotOptimize(form_coded_image(scene().rgb, scene().map, psfs, opt));
  }
  st.SetLabel(to_string(opt.model) + ", PSFs included");
}
BENCHMARK(BM_CodedImageCold)->Arg(0)->Arg(1)->ArgName("occlusion")->Unit(benchmark::kMillisecond)->UseRealTime();

static void BM_CodedImagePlainAll141Layers(benchmark::State& st) {
  set_thread_count(int(st.range(0)));
  PsfCache psfs(optics());
  coded_image_plain_linear(Image(8, 8, 3, 0.5f), constant_psi_map(camera(), 8, 8, 0), psfs);  // warm all PSFs
  for (auto _ : st) benchmark::DoNotOptimize(coded_image_plain_linear(scene().rgb, scene().map, psfs));
  st.SetLabel("linear, every bin over the full frame");
}
BENCHMARK(BM_CodedImagePlainAll141Layers)->Arg(1)->Arg(2)->ArgName("threads")->Unit(benchmark::kMillisecond)
    ->UseRealTime()->Iterations(1);

// Direct vs FFT crossover: one full-frame layer at a Psi whose kernels are of the given size.
static void BM_OneLayer(benchmark::State& st) {
  set_thread_count(1);
  CameraConfig c = camera();
  c.psf.min_kernel_px = c.psf.max_kernel_px = int(st.range(0));
  Optics o(c);
  PsfCache psfs(o);
  const PsiMap m = constant_psi_map(c, 1024, 512, 0.0);
  ImagingOptions opt;
  opt.model = BlurModel::Linear;
  opt.direct_max_kernel_px = st.range(1) ? 0 : 1000;
  form_coded_image(scene().rgb, m, psfs, opt);
  for (auto _ : st) benchmark::DoNotOptimize(form_coded_image(scene().rgb, m, psfs, opt));
  st.SetLabel(st.range(1) ? "fft" : "direct");
}
BENCHMARK(BM_OneLayer)->ArgsProduct({{5, 7, 9, 11, 15, 21}, {0, 1}})->ArgNames({"kernel", "fft"})
    ->Unit(benchmark::kMillisecond)->UseRealTime();

static void BM_SensorReadoutAndDemosaic(benchmark::State& st) {
  set_thread_count(1);
  const Image raw = mosaic(scene().rgb, Cfa::RGGB);
  Noise n;
  for (auto _ : st) {
    Image q = sensor_readout(raw, n, 8, 1);
    benchmark::DoNotOptimize(demosaic(q, Cfa::RGGB));
  }
}
BENCHMARK(BM_SensorReadoutAndDemosaic)->Unit(benchmark::kMillisecond);
