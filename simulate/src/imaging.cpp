#include "phasebench/simulate/imaging.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <memory>
#include <omp.h>

#include "phasebench/core/error.h"
#include "phasebench/core/parallel.h"
#include "catmull_rom.h"
#include "fft.h"

namespace phasebench::simulate {

// ---------------------------------------------------------------- PSF cache
void PsfCache::prepare(const std::vector<int>& bins) {
  std::vector<int> todo;
  {
    std::lock_guard<std::mutex> lock(mu_);
    for (int b : bins)
      if (!cache_.count(b)) todo.push_back(b);
  }
  if (todo.empty()) return;
  const int nc = optics_.channel_count();
  std::vector<std::vector<Kernel>> out(todo.size(), std::vector<Kernel>(nc));
  // Warm the optics' internal tables single-threaded, then read them in parallel.
  out[0][0] = optics_.channel_psf(0, optics_.config().psi_at(todo[0]));
  std::exception_ptr err;
#pragma omp parallel for schedule(dynamic)
  for (int i = 0; i < int(todo.size()) * nc; ++i) {
    if (i == 0) continue;
    try {
      out[i / nc][i % nc] = optics_.channel_psf(i % nc, optics_.config().psi_at(todo[i / nc]));
    } catch (...) {
#pragma omp critical
      err = std::current_exception();
    }
  }
  if (err) std::rethrow_exception(err);
  std::lock_guard<std::mutex> lock(mu_);
  for (std::size_t i = 0; i < todo.size(); ++i)
    if (!cache_.count(todo[i])) cache_[todo[i]] = std::make_unique<std::vector<Kernel>>(std::move(out[i]));
}

const std::vector<Kernel>& PsfCache::kernels(int bin) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    auto it = cache_.find(bin);
    if (it != cache_.end()) return *it->second;
  }
  prepare({bin});
  std::lock_guard<std::mutex> lock(mu_);
  return *cache_.at(bin);
}

int PsfCache::radius(int bin) {
  int r = 0;
  for (const auto& k : kernels(bin)) r = std::max(r, k.size / 2);
  return r;
}

std::size_t PsfCache::size() const {
  std::lock_guard<std::mutex> lock(mu_);
  return cache_.size();
}

namespace {
void load_kernel_into(FftWorkspace& ws, const Kernel& k);
}

std::shared_ptr<const std::vector<std::complex<float>>> PsfCache::spectrum(int bin, int channel, int nx, int ny) {
  const auto key = std::make_tuple(bin, channel, nx, ny);
  {
    std::lock_guard<std::mutex> lock(mu_);
    auto it = spectra_.find(key);
    if (it != spectra_.end()) return it->second;
  }
  const Kernel& k = kernels(bin)[std::size_t(channel)];
  FftWorkspace ws(nx, ny);
  load_kernel_into(ws, k);
  ws.forward(0);
  auto spec = std::make_shared<std::vector<std::complex<float>>>(ws.spectrum(0), ws.spectrum(0) + ws.spectrum_size());
  std::lock_guard<std::mutex> lock(mu_);
  // Bounded: spectra of other sizes (other image sizes) are dropped rather than piling up.
  constexpr std::size_t kMaxBytes = std::size_t(768) << 20;
  const std::size_t bytes = spec->size() * sizeof(std::complex<float>);
  if (spectra_bytes_ + bytes > kMaxBytes) {
    spectra_.clear();
    spectra_bytes_ = 0;
  }
  auto [it, inserted] = spectra_.emplace(key, spec);
  if (inserted) spectra_bytes_ += bytes;
  return it->second;
}

const PsfBasis& PsfCache::basis(double tolerance) {
  std::lock_guard<std::mutex> lock(basis_mu_);
  auto& b = bases_[tolerance];
  if (!b) b = std::make_unique<PsfBasis>(*this, tolerance);
  return *b;
}

BlurModel parse_blur_model(const std::string& s) {
  if (s == "linear") return BlurModel::Linear;
  if (s == "occlusion") return BlurModel::Occlusion;
  throw UsageError("model: expected linear or occlusion, got \"" + s + "\"");
}
std::string to_string(BlurModel m) { return m == BlurModel::Linear ? "linear" : "occlusion"; }

int reflect_index(int i, int n) {
  if (n == 1) return 0;
  const int period = 2 * (n - 1);
  i %= period;
  if (i < 0) i += period;
  return i < n ? i : period - i;
}

namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

struct Rect {  // half-open [x0, x1) x [y0, y1)
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  int w() const { return x1 - x0; }
  int h() const { return y1 - y0; }
  bool empty() const { return x1 <= x0 || y1 <= y0; }
};
Rect dilate(Rect r, int d) { return {r.x0 - d, r.y0 - d, r.x1 + d, r.y1 + d}; }
Rect intersect(Rect a, Rect b) {
  return {std::max(a.x0, b.x0), std::max(a.y0, b.y0), std::min(a.x1, b.x1), std::min(a.y1, b.y1)};
}

// The input padded by reflection: colour planes and bin labels on a (W + 2P) x (H + 2P) canvas.
struct Canvas {
  int w = 0, h = 0, pad = 0, channels = 0;
  std::vector<float> colour;  // planar
  std::vector<int> bin;
  Rect frame() const { return {pad, pad, w - pad, h - pad}; }
  const float* plane(int c) const { return colour.data() + std::size_t(c) * w * h; }
};

Canvas make_canvas(const Image& rgb, const PsiMap& map, int pad) {
  Canvas cv;
  cv.pad = pad;
  cv.w = rgb.width + 2 * pad;
  cv.h = rgb.height + 2 * pad;
  cv.channels = rgb.channels;
  cv.colour.resize(std::size_t(cv.w) * cv.h * rgb.channels);
  cv.bin.resize(std::size_t(cv.w) * cv.h);
  std::vector<int> xs(cv.w);
  for (int x = 0; x < cv.w; ++x) xs[x] = reflect_index(x - pad, rgb.width);
#pragma omp parallel for schedule(static)
  for (int y = 0; y < cv.h; ++y) {
    const int sy = reflect_index(y - pad, rgb.height);
    for (int x = 0; x < cv.w; ++x) {
      const std::size_t s = std::size_t(sy) * rgb.width + xs[x], d = std::size_t(y) * cv.w + x;
      cv.bin[d] = map.bin[s];
      for (int c = 0; c < rgb.channels; ++c) cv.colour[std::size_t(c) * cv.w * cv.h + d] = rgb.plane(c)[s];
    }
  }
  return cv;
}

void check_inputs(const Image& rgb, const PsiMap& map, const Optics& optics) {
  if (rgb.empty()) throw UsageError("coded image: the RGB image is empty");
  if (rgb.channels != optics.channel_count())
    throw UsageError("coded image: the image has " + std::to_string(rgb.channels) + " channels, the camera " +
                     std::to_string(optics.channel_count()));
  if (map.width != rgb.width || map.height != rgb.height)
    throw UsageError("coded image: the Psi map is " + std::to_string(map.width) + "x" + std::to_string(map.height) +
                     ", the image " + std::to_string(rgb.width) + "x" + std::to_string(rgb.height));
  const std::ptrdiff_t n = std::ptrdiff_t(rgb.data.size());
  const float* d = rgb.data.data();
  int bad = 0;
#pragma omp parallel for schedule(static) reduction(| : bad)
  for (std::ptrdiff_t i = 0; i < n; ++i) bad |= !std::isfinite(d[i]);
  if (bad) throw UsageError("coded image: the RGB image holds NaN or infinite values");
}

// One layer's contribution on its output region (canvas coordinates, inside the frame).
struct LayerResult {
  Rect region;
  std::vector<std::vector<float>> value, alpha;  // per channel, region-sized; alpha: occlusion only
};

// out(p) = sum_d h(d) in(p - d) for p in region; `in` is window-sized.
void convolve_direct(const std::vector<float>& in, const Rect& win, const Kernel& k, const Rect& region,
                     std::vector<float>& out) {
  const int r = k.size / 2, rw = region.w();
  out.assign(std::size_t(rw) * region.h(), 0.0f);
  std::vector<double> acc(rw);  // double accumulation: the result is exact to float rounding
  for (int y = region.y0; y < region.y1; ++y) {
    std::fill(acc.begin(), acc.end(), 0.0);
    for (int dy = -r; dy <= r; ++dy) {
      const float* row = in.data() + std::size_t(y - dy - win.y0) * win.w() + (region.x0 - win.x0);
      const double* kr = k.v.data() + std::size_t(dy + r) * k.size;
      for (int dx = -r; dx <= r; ++dx) {
        const double h = kr[dx + r];
        if (h == 0.0) continue;
        const float* src = row - dx;
        for (int x = 0; x < rw; ++x) acc[x] += h * double(src[x]);
      }
    }
    std::copy(acc.begin(), acc.end(), out.begin() + std::ptrdiff_t(y - region.y0) * rw);
  }
}

// Writes the kernel into the workspace's real buffer with its centre at (0, 0), wrapped.
void load_kernel_into(FftWorkspace& ws, const Kernel& k) {
  float* re = ws.real();
  std::fill(re, re + ws.real_size(), 0.0f);
  const int r = k.size / 2;
  for (int dy = -r; dy <= r; ++dy)
    for (int dx = -r; dx <= r; ++dx) {
      const int x = (dx + ws.nx()) % ws.nx(), y = (dy + ws.ny()) % ws.ny();
      re[std::size_t(y) * ws.nx() + x] = float(k.at(dx + r, dy + r));
    }
}
// Copies the sub-rectangle `sub` of a window-sized buffer to the transform buffer's corner.
void load_subwindow(FftWorkspace& ws, const std::vector<float>& in, const Rect& win, const Rect& sub) {
  float* re = ws.real();
  std::fill(re, re + ws.real_size(), 0.0f);
  for (int y = sub.y0; y < sub.y1; ++y)
    std::copy_n(in.data() + std::size_t(y - win.y0) * win.w() + (sub.x0 - win.x0), sub.w(),
                re + std::size_t(y - sub.y0) * ws.nx());
}
void load_window(FftWorkspace& ws, const std::vector<float>& in, const Rect& win) {
  float* re = ws.real();
  std::fill(re, re + ws.real_size(), 0.0f);
  for (int y = 0; y < win.h(); ++y)
    std::copy_n(in.data() + std::size_t(y) * win.w(), win.w(), re + std::size_t(y) * ws.nx());
}
// Reads the region (canvas coordinates) from the transform buffer, whose index (0, 0) is the
// window's corner; positions left of or above the window wrap around (the buffer is circular).
void read_region(FftWorkspace& ws, const Rect& win, const Rect& region, std::vector<float>& out) {
  out.resize(std::size_t(region.w()) * region.h());
  const int nx = ws.nx(), ny = ws.ny();
  for (int y = region.y0; y < region.y1; ++y) {
    const float* row = ws.real() + std::size_t(((y - win.y0) % ny + ny) % ny) * nx;
    float* o = out.data() + std::size_t(y - region.y0) * region.w();
    int x = region.x0, ix = ((x - win.x0) % nx + nx) % nx;
    for (; x < region.x1; ++x, ++o) {
      *o = row[ix];
      if (++ix == nx) ix = 0;
    }
  }
}

LayerResult compute_layer(const Canvas& cv, int bin, const Rect& bbox, const Rect& region, int radius,
                          const std::vector<Kernel>& ks, const ImagingOptions& opt, bool& used_fft) {
  const bool occl = opt.model == BlurModel::Occlusion;
  const int nc = cv.channels;
  // Window: every input pixel within the kernel radius of the region (inside the canvas by construction).
  const Rect win = dilate(region, radius);
  const std::size_t wn = std::size_t(win.w()) * win.h();
  std::vector<float> alpha(wn), cumulative(occl ? wn : 0);
  std::vector<std::vector<float>> colour(nc, std::vector<float>(wn));
  for (int y = win.y0; y < win.y1; ++y)
    for (int x = win.x0; x < win.x1; ++x) {
      const std::size_t s = std::size_t(y) * cv.w + x, d = std::size_t(y - win.y0) * win.w() + (x - win.x0);
      const float a = cv.bin[s] == bin ? 1.0f : 0.0f;
      alpha[d] = a;
      if (occl) cumulative[d] = cv.bin[s] <= bin ? 1.0f : 0.0f;
      for (int c = 0; c < nc; ++c) colour[c][d] = a * cv.plane(c)[s];
    }

  LayerResult res;
  res.region = region;
  res.value.resize(nc);
  if (occl) res.alpha.resize(nc);

  int kmax = 0;
  for (const auto& k : ks) kmax = std::max(kmax, k.size);
  used_fft = kmax > opt.direct_max_kernel_px;
  // Channels run in parallel when this layer is not already inside a parallel region (one-layer
  // images); each channel's arithmetic is the same either way, so the bytes are too.
  const bool par = !omp_in_parallel() && thread_count() > 1;

  auto normalise = [&](int c, const std::vector<float>& blurred_alpha, const std::vector<float>& blurred_cum) {
    auto& v = res.value[c];
    auto& a = res.alpha[c];
    a.resize(v.size());
    for (std::size_t i = 0; i < v.size(); ++i) {
      const float e = blurred_cum[i];
      if (e > float(opt.min_blurred_alpha)) {
        v[i] /= e;
        a[i] = std::clamp(blurred_alpha[i] / e, 0.0f, 1.0f);
      } else {
        v[i] = 0.0f;
        a[i] = 0.0f;
      }
    }
  };

  if (!used_fft) {
#pragma omp parallel for schedule(static) if (par)
    for (int c = 0; c < nc; ++c) {
      convolve_direct(colour[c], win, ks[c], region, res.value[c]);
      if (occl) {
        std::vector<float> ba, bc;
        convolve_direct(alpha, win, ks[c], region, ba);
        convolve_direct(cumulative, win, ks[c], region, bc);
        normalise(c, ba, bc);
      }
    }
    return res;
  }

  // FFT, one transform size per layer, chosen so that the circular wrap never reaches a pixel that
  // is read. Linear: the input is zero outside the layer's bounding box, so transforming the box
  // with room for the kernel (box + 2r) gives the exact linear convolution on the region (at most
  // box + r on each side). Occlusion: the cumulative alpha is not confined to the box; the window
  // (region + r) is transformed and the region lies r inside it.
  const Rect fwin = occl ? win : bbox;
  const int extra = occl ? 0 : 2 * radius;
  const int nx = fft_size(fwin.w() + extra), ny = fft_size(fwin.h() + extra);
  std::vector<std::unique_ptr<FftWorkspace>> ws(nc);
  enum { kAlpha = 0, kCum = 1, kKernel = 2, kProduct = 3, kColour = 4 };
  std::exception_ptr err;
#pragma omp parallel for schedule(static) if (par)
  for (int c = 0; c < nc; ++c) {
    try {
      ws[c] = std::make_unique<FftWorkspace>(nx, ny);
      FftWorkspace& w = *ws[c];
      if (occl) {
        load_window(w, colour[c], win);
        w.forward(kColour);
        if (c < 2) {  // the alpha and cumulative-alpha spectra, shared by the channels
          load_window(w, c == 0 ? alpha : cumulative, win);
          w.forward(c == 0 ? kAlpha : kCum);
        }
      } else {
        load_subwindow(w, colour[c], win, bbox);
        w.forward(kColour);
      }
    } catch (...) {
#pragma omp critical
      err = std::current_exception();
    }
  }
  if (err) std::rethrow_exception(err);
  if (occl && nc < 2) {
    load_window(*ws[0], cumulative, win);
    ws[0]->forward(kCum);
  }
  const std::complex<float>* alpha_spec = occl ? ws[0]->spectrum(kAlpha) : nullptr;
  const std::complex<float>* cum_spec = occl ? ws[nc < 2 ? 0 : 1]->spectrum(kCum) : nullptr;
#pragma omp parallel for schedule(static) if (par)
  for (int c = 0; c < nc; ++c) {
    try {
      FftWorkspace& w = *ws[c];
      const std::size_t ns = w.spectrum_size();
      auto convolve_spectrum = [&](const std::complex<float>* a, std::vector<float>& out) {
        const auto* k = w.spectrum(kKernel);
        auto* p = w.spectrum(kProduct);
        for (std::size_t i = 0; i < ns; ++i) p[i] = a[i] * k[i];
        w.inverse(kProduct);
        read_region(w, fwin, region, out);
      };
      load_kernel_into(w, ks[c]);
      w.forward(kKernel);
      convolve_spectrum(w.spectrum(kColour), res.value[c]);
      if (occl) {
        std::vector<float> ba, bc;
        convolve_spectrum(alpha_spec, ba);
        convolve_spectrum(cum_spec, bc);
        normalise(c, ba, bc);
      }
    } catch (...) {
#pragma omp critical
      err = std::current_exception();
    }
  }
  if (err) std::rethrow_exception(err);
  return res;
}

// ---------------------------------------------------------------- tiles
// FFT cost in n log n units, with the penalty measured for transforms that leave the cache
// (FFTW_ESTIMATE r2c on this class of CPU: 0.20 ns per n log n up to 2^18 points, 0.26 at 2^19.5,
// 0.31 at 2^20.3). Deterministic: the algorithm choice never depends on a timing.
double fft_cost(int nx, int ny) {
  const double n = double(nx) * ny, l = std::log2(n);
  return n * l * (1 + 0.25 * std::max(0.0, l - 18));
}

// Tiles of side T. Linear model: overlap-add over the canvas (each input pixel in one tile; a tile's
// blurred block reaches `pad` beyond it). Occlusion: overlap-save over the frame (each output pixel
// in one tile, which reads its window, the tile plus `pad` on every side). One transform size for
// every tile, so the kernels' spectra are shared.
struct TilePlan {
  bool overlap_add = false;
  int tile = 0, nx = 0, ny = 0, tiles_x = 0, tiles_y = 0, pad = 0;
  double cost = 0;
  std::vector<std::vector<std::pair<int, int>>> bins;  // per tile: (bin, pixels), bins ascending
  std::vector<int> group_ref;  // grouped occlusion model: per group of bins, the bin whose kernel blurs C_{<g}
  // Canvas rectangles: the pixels a tile reads and the region it writes.
  Rect input(int i, const Canvas& cv) const {
    const int tx = i % tiles_x, ty = i / tiles_x;
    if (overlap_add) return intersect({tx * tile, ty * tile, tx * tile + tile, ty * tile + tile}, {0, 0, cv.w, cv.h});
    const Rect o = output(i, cv);
    return dilate(o, pad);
  }
  Rect output(int i, const Canvas& cv) const {
    const int tx = i % tiles_x, ty = i / tiles_x;
    if (overlap_add) return intersect(dilate(input(i, cv), pad), cv.frame());
    return intersect({pad + tx * tile, pad + ty * tile, pad + tx * tile + tile, pad + ty * tile + tile}, cv.frame());
  }
};

TilePlan plan_tiles(const Canvas& cv, int T, int nbins, const ImagingOptions& opt) {
  TilePlan p;
  p.overlap_add = opt.model != BlurModel::Occlusion;
  p.tile = T;
  p.pad = cv.pad;
  const Rect frame = cv.frame();
  const int span_x = p.overlap_add ? cv.w : frame.w(), span_y = p.overlap_add ? cv.h : frame.h();
  p.tiles_x = (span_x + T - 1) / T;
  p.tiles_y = (span_y + T - 1) / T;
  p.nx = fft_size(std::min(T, span_x) + 2 * cv.pad);
  p.ny = fft_size(std::min(T, span_y) + 2 * cv.pad);
  const double unit = fft_cost(p.nx, p.ny);
  const double kernel_area = double(2 * cv.pad + 1) * (2 * cv.pad + 1);
  std::vector<int> count(std::size_t(nbins), 0), used(std::size_t(nbins), 0);
  for (int i = 0; i < p.tiles_x * p.tiles_y; ++i) {
    const Rect r = p.input(i, cv);
    std::fill(count.begin(), count.end(), 0);
    for (int y = r.y0; y < r.y1; ++y) {
      const int* row = cv.bin.data() + std::size_t(y) * cv.w;
      for (int x = r.x0; x < r.x1; ++x) ++count[std::size_t(row[x])];
    }
    std::vector<std::pair<int, int>> present;
    for (int b = 0; b < nbins; ++b)
      if (count[std::size_t(b)]) present.push_back({b, count[std::size_t(b)]}), used[std::size_t(b)] = 1;
    // Per transform also ~1 unit of copying, masking and multiply-adds over the spectrum.
    // Occlusion: per bin 4 forward and 9 inverse transforms, 2 inverses fewer for the back and
    // the front bin of the tile; one bin: 3 + 3.
    if (!p.overlap_add && opt.occlusion_group_bins > 1) {
      // Grouped: per bin the mask and colour forwards (4), per group 9 inverses (back 6) and the
      // cumulative's forward (the front group's, which is skipped, counted too: it is one unit).
      const int G = opt.occlusion_group_bins;
      for (std::size_t k = 0; k < present.size(); ++k) {
        const int n = present[k].second;
        p.cost += n <= 4 * opt.scatter_max_pixels ? 6.0 * n * kernel_area * 0.2 : 4 * 1.15 * unit;
        const bool first = k == 0 || present[k - 1].first / G != present[k].first / G;
        if (first) p.cost += ((k == 0 ? 6 : 9) + 1) * 1.15 * unit;
      }
    } else if (!p.overlap_add) {
      if (present.size() == 1) p.cost += 6.5 * unit;
      for (std::size_t k = 0; present.size() > 1 && k < present.size(); ++k) {
        const bool end = k == 0 || k + 1 == present.size();
        const int n = present[k].second;
        if (n <= 4 * opt.scatter_max_pixels)  // two direct sums per channel, 1-4 transforms
          p.cost += 6.0 * n * kernel_area * 0.2 + (k == 0 ? 1 : k + 1 == present.size() ? 0 : 4) * 1.15 * unit;
        else
          p.cost += (end ? 10 : 13) * 1.15 * unit;
      }
    }
    else {
      for (const auto& [b, n] : present)
        p.cost += n <= opt.scatter_max_pixels ? 3.0 * n * kernel_area * 0.4 : 4.5 * unit;
      p.cost += 3 * unit;
    }
    p.bins.push_back(std::move(present));
  }
  for (int u : used) p.cost += u ? 3 * unit : 0;  // kernel spectra (cached after the first image)
  return p;
}

// The cost of the layers algorithm in the same units (per layer and channel: colour and kernel
// forward, one inverse; occlusion two more inverses and the alpha and cumulative transforms).
double layers_cost(const std::vector<Rect>& bboxes, const std::vector<int>& radii, bool occl) {
  double c = 0;
  for (std::size_t i = 0; i < bboxes.size(); ++i) {
    const int r = radii[i];
    const Rect w = dilate(bboxes[i], r);
    // 10 and 20 transform units, times 1.3 and 1.7: the layers' odd transform sizes and the
    // occlusion layers' large windows run slower per n log n than the tiles' (measured on the
    // benchmark's five real depth maps, 2026-12-16).
    c += (occl ? 34 : 13) * fft_cost(fft_size(w.w() + r), fft_size(w.h() + r));
  }
  return c;
}

struct TileStats {
  long long transforms = 0, scattered = 0;
};

// y += a x over n doubles. Cloned for AVX2 and chosen at load time (no FMA in the clone: each
// element is the same multiply and add as in the baseline, so the bytes do not depend on the CPU).
__attribute__((target_clones("avx2", "default"))) void axpy(double* y, const double* x, double a, int n) {
  for (int i = 0; i < n; ++i) y[i] += a * x[i];
}

// acc += x * h over n complex values, written out (std::complex's operator* checks for NaN and
// does not vectorise).
__attribute__((target_clones("avx2", "default"))) void multiply_add(std::complex<float>* acc, const std::complex<float>* x, const std::complex<float>* h, std::size_t n) {
  float* __restrict a = reinterpret_cast<float*>(acc);
  const float* __restrict p = reinterpret_cast<const float*>(x);
  const float* __restrict q = reinterpret_cast<const float*>(h);
  for (std::size_t i = 0; i < n; ++i) {
    const float xr = p[2 * i], xi = p[2 * i + 1], hr = q[2 * i], hi = q[2 * i + 1];
    a[2 * i] += xr * hr - xi * hi;
    a[2 * i + 1] += xr * hi + xi * hr;
  }
}
__attribute__((target_clones("avx2", "default"))) void multiply(std::complex<float>* out, const std::complex<float>* x, const std::complex<float>* h, std::size_t n) {
  float* __restrict a = reinterpret_cast<float*>(out);
  const float* __restrict p = reinterpret_cast<const float*>(x);
  const float* __restrict q = reinterpret_cast<const float*>(h);
  for (std::size_t i = 0; i < n; ++i) {
    const float xr = p[2 * i], xi = p[2 * i + 1], hr = q[2 * i], hi = q[2 * i + 1];
    a[2 * i] = xr * hr - xi * hi;
    a[2 * i + 1] = xr * hi + xi * hr;
  }
}

// The pixels of each present bin inside a rectangle (canvas offsets), bins as in `present`.
std::vector<std::vector<std::uint32_t>> bucket(const Canvas& cv, const Rect& r, const std::vector<std::pair<int, int>>& present) {
  std::vector<int> slot(256 + 1, -1);
  int maxb = 0;
  for (const auto& [b, n] : present) maxb = std::max(maxb, b);
  slot.assign(std::size_t(maxb) + 1, -1);
  std::vector<std::vector<std::uint32_t>> px(present.size());
  for (std::size_t k = 0; k < present.size(); ++k) {
    slot[std::size_t(present[k].first)] = int(k);
    px[k].reserve(std::size_t(present[k].second));
  }
  for (int y = r.y0; y < r.y1; ++y)
    for (int x = r.x0; x < r.x1; ++x) {
      const std::size_t q = std::size_t(y) * cv.w + x;
      const int b = cv.bin[q];
      if (b <= maxb && slot[std::size_t(b)] >= 0) px[std::size_t(slot[std::size_t(b)])].push_back(std::uint32_t(q));
    }
  return px;
}

// out(P) += w(Q) h(P - Q) over the given pixels Q (w: the plane's value, or 1 where plane is null),
// for P in `region` (out region-sized, row-major): the direct path for bins with few pixels in a tile.
void scatter(const Canvas& cv, const std::vector<std::uint32_t>& pixels, const float* plane, const Kernel& kr, const Rect& region,
             double* out) {
  const int r = kr.size / 2, rw = region.w();
  for (const std::uint32_t q : pixels) {
    const int qx = int(q % std::uint32_t(cv.w)), qy = int(q / std::uint32_t(cv.w));
    const double v = plane ? double(plane[q]) : 1.0;
    // The kernel's rows and columns that land in the region, so the inner loop is branch-free.
    const int dy0 = std::max(-r, region.y0 - qy), dy1 = std::min(r, region.y1 - 1 - qy);
    const int dx0 = std::max(-r, region.x0 - qx), dx1 = std::min(r, region.x1 - 1 - qx);
    if (dx1 < dx0) continue;
    for (int dy = dy0; dy <= dy1; ++dy)
      axpy(out + std::size_t(qy + dy - region.y0) * rw + (qx + dx0 - region.x0),
           kr.v.data() + std::size_t(dy + r) * kr.size + (dx0 + r), v, dx1 - dx0 + 1);
  }
}

// One overlap-add tile of the linear model: its pixels' light through each bin's kernel, summed in
// the frequency domain (one inverse per channel), small bins scattered; the block it writes is
// its input rectangle plus `pad` (canvas coordinates, clipped to the frame).
struct Block {
  Rect region;                           // canvas coordinates
  std::vector<std::vector<float>> value;  // per channel, region-sized
};
Block linear_tile(const Canvas& cv, const TilePlan& plan, int i, PsfCache& psfs, const ImagingOptions& opt, FftWorkspace& ws,
                  TileStats& st) {
  const Rect in = plan.input(i, cv);
  Block blk;
  blk.region = plan.output(i, cv);
  const auto& present = plan.bins[std::size_t(i)];
  const auto px = bucket(cv, in, present);
  const std::size_t ns = ws.spectrum_size();
  const int rw = blk.region.w(), rh = blk.region.h(), nx = ws.nx(), ny = ws.ny();
  blk.value.assign(std::size_t(cv.channels), std::vector<float>(std::size_t(std::max(0, rw)) * std::max(0, rh), 0.0f));
  if (blk.region.empty()) return blk;
  std::vector<double> spatial;
  for (int c = 0; c < cv.channels; ++c) {
    std::complex<float>* acc = ws.spectrum(1);
    bool any_fft = false;
    spatial.assign(std::size_t(rw) * rh, 0.0);
    const float* plane = cv.plane(c);
    for (std::size_t k = 0; k < present.size(); ++k) {
      const int b = present[k].first;
      if (int(px[k].size()) <= opt.scatter_max_pixels) {
        // out(P) += I(Q) h(P - Q) for the bin's pixels Q, P in the block.
        scatter(cv, px[k], plane, psfs.kernels(b)[std::size_t(c)], blk.region, spatial.data());
        if (c == 0) st.scattered += (long long)px[k].size();
        continue;
      }
      // The tile's pixels of this bin at transform index (x - in.x0, y - in.y0).
      float* re = ws.real();
      std::fill(re, re + ws.real_size(), 0.0f);
      for (const std::uint32_t q : px[k]) {
        const int qx = int(q % std::uint32_t(cv.w)), qy = int(q / std::uint32_t(cv.w));
        re[std::size_t(qy - in.y0) * nx + (qx - in.x0)] = plane[q];
      }
      ws.forward(0);
      if (c == 0) ++st.transforms;
      const auto spec = psfs.spectrum(b, c, nx, ny);
      if (!any_fft) multiply(acc, ws.spectrum(0), spec->data(), ns);
      else multiply_add(acc, ws.spectrum(0), spec->data(), ns);
      any_fft = true;
    }
    if (any_fft) ws.inverse(1);
    float* o = blk.value[std::size_t(c)].data();
    for (int y = blk.region.y0; y < blk.region.y1; ++y) {
      // Output position P is transform index P - in (negative indices wrap to the end: N >= T + 2 pad).
      const int iy = ((y - in.y0) % ny + ny) % ny;
      const float* row = ws.real() + std::size_t(iy) * nx;
      const double* srow = spatial.data() + std::size_t(y - blk.region.y0) * rw;
      float* orow = o + std::size_t(y - blk.region.y0) * rw;
      for (int x = blk.region.x0; x < blk.region.x1; ++x) {
        const int ix = ((x - in.x0) % nx + nx) % nx;
        orow[x - blk.region.x0] = float((any_fft ? double(row[ix]) : 0.0) + srow[x - blk.region.x0]);
      }
    }
  }
  return blk;
}

// Writes the given pixels (canvas offsets) into the transform buffer at their window position:
// the plane's value, or 1 where plane is null; `clear` zeroes the buffer first.
void load_pixels(FftWorkspace& ws, const Canvas& cv, const Rect& win, const std::vector<std::uint32_t>& pixels, const float* plane,
                 bool clear) {
  float* re = ws.real();
  if (clear) std::fill(re, re + ws.real_size(), 0.0f);
  const int nx = ws.nx();
  for (const std::uint32_t q : pixels) {
    const int qx = int(q % std::uint32_t(cv.w)), qy = int(q / std::uint32_t(cv.w));
    re[std::size_t(qy - win.y0) * nx + (qx - win.x0)] = plane ? plane[q] : 1.0f;
  }
}

// One overlap-save tile of the occlusion model: bins back to front, each blurred colour and alpha
// normalised by the blurred cumulative alpha E_b = h_b * (M_1 + ... + M_b) (its spectrum a running
// sum), then composited front over back.
Block occlusion_tile(const Canvas& cv, const TilePlan& plan, int i, PsfCache& psfs, const ImagingOptions& opt, FftWorkspace& ws,
                     TileStats& st) {
  Block blk;
  blk.region = plan.output(i, cv);
  const Rect win = plan.input(i, cv);
  const auto& present = plan.bins[std::size_t(i)];
  const auto px = bucket(cv, win, present);
  const std::size_t ns = ws.spectrum_size();
  const int rw = blk.region.w(), rh = blk.region.h(), nc = cv.channels, nx = ws.nx(), ny = ws.ny();
  enum { kScratch = 0, kMask = 1, kCum = 2, kColour = 3, kProduct = 4 };
  std::complex<float>* cum = ws.spectrum(kCum);
  std::fill(cum, cum + ns, std::complex<float>(0, 0));
  // The cumulative mask's spectrum gains a bin's mask (FFT is linear).
  auto add_to_cumulative = [&](const std::complex<float>* mask) {
    for (std::size_t j = 0; j < ns; ++j) cum[j] += mask[j];
  };
  blk.value.assign(std::size_t(nc), std::vector<float>(std::size_t(rw) * rh, 0.0f));
  std::vector<float> value(std::size_t(rw) * rh), ba(value.size()), bc(value.size());
  auto load = [&](const std::vector<std::uint32_t>& pixels, const float* plane) { load_pixels(ws, cv, win, pixels, plane, true); };
  // The region lies `pad` inside the window: transform index (x - win.x0, y - win.y0), no wrap.
  auto inverse_product = [&](const std::complex<float>* a, const std::complex<float>* h, std::vector<float>& dst) {
    multiply(ws.spectrum(kProduct), a, h, ns);
    ws.inverse(kProduct);
    for (int y = 0; y < rh; ++y)
      std::copy_n(ws.real() + std::size_t(y + blk.region.y0 - win.y0) * nx + (blk.region.x0 - win.x0), rw, dst.data() + std::size_t(y) * rw);
  };
  // Bins with few pixels in the window are scattered directly: l_b and a_b by the direct sum, and
  // E_b = h_b * (M_1 + ... + M_{b-1}) + a_b (one inverse per channel; none for the back or front bin),
  // the mask folded into the cumulative spectrum by one forward transform unless b is the front bin.
  const std::size_t scatter_max = std::size_t(4) * std::size_t(std::max(0, opt.scatter_max_pixels));
  std::vector<double> sl, sa;
  // What the window holds spares transforms (the window holds every pixel the region reads):
  //   the back bin present: M_1 + ... + M_b = M_b there, so E_b = h_b * M_b and a_b = 1: out = l_b;
  //   the front bin present: the cumulative mask is 1 over the window, so E_b = 1 on the region;
  //   both (one bin): out = h_b * I, one inverse per channel.
  for (std::size_t k = 0; k < present.size(); ++k) {
    const int b = present[k].first;
    const bool back = k == 0, front = k + 1 == present.size();
    if (px[k].size() <= scatter_max) {
      st.scattered += (long long)px[k].size();
      for (int c = 0; c < nc; ++c) {
        const Kernel& kr = psfs.kernels(b)[std::size_t(c)];
        sl.assign(value.size(), 0.0);
        sa.assign(value.size(), 0.0);
        scatter(cv, px[k], cv.plane(c), kr, blk.region, sl.data());
        scatter(cv, px[k], nullptr, kr, blk.region, sa.data());
        std::vector<float>& o = blk.value[std::size_t(c)];
        if (back && front) {
          for (std::size_t j = 0; j < o.size(); ++j) o[j] = float(sl[j]);
          continue;
        }
        if (front) {
          for (std::size_t j = 0; j < o.size(); ++j) o[j] = float(sl[j] + (1.0 - std::clamp(sa[j], 0.0, 1.0)) * o[j]);
          continue;
        }
        if (!back) inverse_product(cum, psfs.spectrum(b, c, nx, ny)->data(), bc);
        for (std::size_t j = 0; j < o.size(); ++j) {
          const double e = (back ? 0.0 : double(bc[j])) + sa[j];
          if (e > opt.min_blurred_alpha) o[j] = float(sl[j] / e + (1.0 - std::clamp(sa[j] / e, 0.0, 1.0)) * o[j]);
        }
      }
      if (!front) {
        load(px[k], nullptr);
        ws.forward(kMask);
        ++st.transforms;
        add_to_cumulative(ws.spectrum(kMask));
      }
      continue;
    }
    const std::complex<float>* mask = nullptr;
    if (!(back && front)) {
      load(px[k], nullptr);
      ws.forward(kMask);
      ++st.transforms;
      mask = ws.spectrum(kMask);
      if (!front) add_to_cumulative(mask);
    }
    for (int c = 0; c < nc; ++c) {
      const auto spec = psfs.spectrum(b, c, nx, ny);
      load(px[k], cv.plane(c));
      ws.forward(kColour);
      inverse_product(ws.spectrum(kColour), spec->data(), value);
      std::vector<float>& o = blk.value[std::size_t(c)];
      if (back && front) {
        o = value;
        continue;
      }
      inverse_product(mask, spec->data(), ba);
      if (front) {
        for (std::size_t j = 0; j < value.size(); ++j) o[j] = value[j] + (1.0f - std::clamp(ba[j], 0.0f, 1.0f)) * o[j];
        continue;
      }
      if (!back) inverse_product(cum, spec->data(), bc);
      const std::vector<float>& e_of = back ? ba : bc;
      for (std::size_t j = 0; j < value.size(); ++j) {
        const float e = e_of[j];
        if (e > float(opt.min_blurred_alpha)) o[j] = value[j] / e + (1.0f - std::clamp(ba[j] / e, 0.0f, 1.0f)) * o[j];
      }
    }
  }
  return blk;
}

// One overlap-save tile of the grouped occlusion model (ImagingOptions::occlusion_group_bins = G > 1):
// the occlusion model with occlusion resolved between groups of G adjacent Psi bins, each group
// linear inside: for groups g back to front, L_g = sum_{b in g} h_b * (I M_b), A_g = sum h_b * M_b,
// E_g = A_g + h_{ref(g)} * C_{<g} (C_{<g}: the masks of the groups behind g; ref(g): the group's
// occupied bin nearest its middle), out = L_g / E_g + (1 - A_g / E_g) out. G = 1 is the exact model;
// uniform radiance stays uniform for any G (L_g = c A_g); one group is the normalised linear model
// L / A. Cost per bin: the colour and mask forward transforms, products summed in the frequency
// domain; per group and channel three inverses (two for the back group).
Block grouped_occlusion_tile(const Canvas& cv, const TilePlan& plan, int i, PsfCache& psfs, const ImagingOptions& opt,
                             FftWorkspace& ws, TileStats& st) {
  Block blk;
  blk.region = plan.output(i, cv);
  const Rect win = plan.input(i, cv);
  const auto& present = plan.bins[std::size_t(i)];
  const auto px = bucket(cv, win, present);
  const std::size_t ns = ws.spectrum_size();
  const int rw = blk.region.w(), rh = blk.region.h(), nc = cv.channels, nx = ws.nx(), ny = ws.ny();
  const int G = opt.occlusion_group_bins;
  enum { kColour = 0, kMask = 1, kCum = 2, kProduct = 3 };
  std::complex<float>* cum = ws.spectrum(kCum);
  std::fill(cum, cum + ns, std::complex<float>(0, 0));
  const std::size_t nch = static_cast<std::size_t>(nc);
  std::vector<std::vector<std::complex<float>>> lacc(nch, std::vector<std::complex<float>>(ns)), aacc = lacc;
  std::vector<std::vector<double>> sl(nch), sa(nch);
  blk.value.assign(std::size_t(nc), std::vector<float>(std::size_t(rw) * rh, 0.0f));
  std::vector<float> value(std::size_t(rw) * rh), ba(value.size()), be(value.size());
  auto load = [&](const std::vector<std::uint32_t>& pixels, const float* plane, bool clear) {
    load_pixels(ws, cv, win, pixels, plane, clear);
  };
  // The region lies `pad` inside the window: transform index (x - win.x0, y - win.y0), no wrap.
  // The spectrum is copied to the product slot (the inverse destroys it) unless it is that slot.
  auto inverse_of = [&](const std::complex<float>* spec, const std::vector<double>& spatial, std::vector<float>& dst) {
    if (spec != ws.spectrum(kProduct)) std::copy_n(spec, ns, ws.spectrum(kProduct));
    ws.inverse(kProduct);
    for (int y = 0; y < rh; ++y) {
      const float* row = ws.real() + std::size_t(y + blk.region.y0 - win.y0) * nx + (blk.region.x0 - win.x0);
      for (int x = 0; x < rw; ++x) dst[std::size_t(y) * rw + x] = float(double(row[x]) + spatial[std::size_t(y) * rw + x]);
    }
  };
  const std::size_t scatter_max = std::size_t(4) * std::size_t(std::max(0, opt.scatter_max_pixels));
  for (std::size_t k0 = 0; k0 < present.size();) {
    const int g = present[k0].first / G;
    std::size_t k1 = k0;
    while (k1 < present.size() && present[k1].first / G == g) ++k1;
    const bool back = k0 == 0, front = k1 == present.size();
    for (int c = 0; c < nc; ++c) {
      std::fill(lacc[std::size_t(c)].begin(), lacc[std::size_t(c)].end(), std::complex<float>(0, 0));
      std::fill(aacc[std::size_t(c)].begin(), aacc[std::size_t(c)].end(), std::complex<float>(0, 0));
      sl[std::size_t(c)].assign(value.size(), 0.0);
      sa[std::size_t(c)].assign(value.size(), 0.0);
    }
    for (std::size_t k = k0; k < k1; ++k) {
      const int b = present[k].first;
      if (px[k].size() <= scatter_max) {
        st.scattered += (long long)px[k].size();
        for (int c = 0; c < nc; ++c) {
          const Kernel& kr = psfs.kernels(b)[std::size_t(c)];
          scatter(cv, px[k], cv.plane(c), kr, blk.region, sl[std::size_t(c)].data());
          scatter(cv, px[k], nullptr, kr, blk.region, sa[std::size_t(c)].data());
        }
        continue;
      }
      load(px[k], nullptr, true);
      ws.forward(kMask);
      ++st.transforms;
      for (int c = 0; c < nc; ++c) {
        const auto spec = psfs.spectrum(b, c, nx, ny);
        multiply_add(aacc[std::size_t(c)].data(), ws.spectrum(kMask), spec->data(), ns);
        load(px[k], cv.plane(c), false);  // the same pixels: overwrite the mask's ones
        ws.forward(kColour);
        multiply_add(lacc[std::size_t(c)].data(), ws.spectrum(kColour), spec->data(), ns);
      }
    }
    const int ref = plan.group_ref[std::size_t(g)];
    for (int c = 0; c < nc; ++c) {
      if (!back) {  // E_g's spectrum: A_g + H_ref C_{<g}
        const auto href = psfs.spectrum(ref, c, nx, ny);
        std::complex<float>* e = ws.spectrum(kProduct);
        std::copy_n(aacc[std::size_t(c)].data(), ns, e);
        multiply_add(e, cum, href->data(), ns);
        inverse_of(e, sa[std::size_t(c)], be);
      }
      inverse_of(lacc[std::size_t(c)].data(), sl[std::size_t(c)], value);
      inverse_of(aacc[std::size_t(c)].data(), sa[std::size_t(c)], ba);
      const std::vector<float>& e_of = back ? ba : be;
      std::vector<float>& o = blk.value[std::size_t(c)];
      for (std::size_t j = 0; j < value.size(); ++j) {
        const float e = e_of[j];
        if (e > float(opt.min_blurred_alpha)) o[j] = value[j] / e + (1.0f - std::clamp(ba[j] / e, 0.0f, 1.0f)) * o[j];
      }
    }
    if (!front) {  // the group's masks join the cumulative: one forward transform
      float* re = ws.real();
      std::fill(re, re + ws.real_size(), 0.0f);
      for (std::size_t k = k0; k < k1; ++k) load(px[k], nullptr, false);
      ws.forward(kMask);
      ++st.transforms;
      const std::complex<float>* m = ws.spectrum(kMask);
      for (std::size_t j = 0; j < ns; ++j) cum[j] += m[j];
    }
    k0 = k1;
  }
  return blk;
}

void run_tiles(const Canvas& cv, const TilePlan& plan, int W, PsfCache& psfs, const ImagingOptions& opt, Image& out,
               TileStats& total) {
  const int n = plan.tiles_x * plan.tiles_y;
  // The kernels' spectra first (in parallel), so the tiles only read the cache.
  std::vector<int> bins;
  for (const auto& t : plan.bins)
    for (const auto& [b, c] : t) bins.push_back(b);
  std::sort(bins.begin(), bins.end());
  bins.erase(std::unique(bins.begin(), bins.end()), bins.end());
  std::exception_ptr err;
#pragma omp parallel for schedule(dynamic, 1)
  for (int i = 0; i < int(bins.size()) * cv.channels; ++i) {
    try {
      psfs.spectrum(bins[std::size_t(i / cv.channels)], i % cv.channels, plan.nx, plan.ny);
    } catch (...) {
#pragma omp critical
      err = std::current_exception();
    }
  }
  if (err) std::rethrow_exception(err);
  // Tiles in batches computed in parallel, then added in tile order (overlap-add blocks overlap):
  // the same bytes whatever the thread count.
  // Larger batches even out the tiles' unequal work between the threads; bounded to ~64 MB of blocks.
  const double block_bytes = double(plan.tile + 2 * plan.pad) * (plan.tile + 2 * plan.pad) * cv.channels * sizeof(float);
  const int batch = std::clamp(int((64 << 20) / block_bytes), 2 * thread_count(), 8 * thread_count());
  for (int b0 = 0; b0 < n; b0 += batch) {
    const int m = std::min(batch, n - b0);
    std::vector<Block> blocks(static_cast<std::size_t>(m));
#pragma omp parallel
    {
      std::unique_ptr<FftWorkspace> ws;
      TileStats mine;
#pragma omp for schedule(dynamic, 1)
      for (int j = 0; j < m; ++j) {
        try {
          if (!ws) ws = std::make_unique<FftWorkspace>(plan.nx, plan.ny);
          blocks[std::size_t(j)] = plan.overlap_add                  ? linear_tile(cv, plan, b0 + j, psfs, opt, *ws, mine)
                                   : opt.occlusion_group_bins > 1 ? grouped_occlusion_tile(cv, plan, b0 + j, psfs, opt, *ws, mine)
                                                                  : occlusion_tile(cv, plan, b0 + j, psfs, opt, *ws, mine);
        } catch (...) {
#pragma omp critical
          err = std::current_exception();
        }
      }
#pragma omp critical
      {
        total.transforms += mine.transforms;
        total.scattered += mine.scattered;
      }
    }
    if (err) std::rethrow_exception(err);
    // Rows in parallel; within a row the blocks are added in tile order (the same sums, so the
    // same bytes, at any thread count).
    int y_lo = cv.h, y_hi = 0;
    for (const Block& blk : blocks) y_lo = std::min(y_lo, blk.region.y0), y_hi = std::max(y_hi, blk.region.y1);
#pragma omp parallel for schedule(static)
    for (int y = y_lo; y < y_hi; ++y)
      for (const Block& blk : blocks) {
        const Rect& R = blk.region;
        if (y < R.y0 || y >= R.y1) continue;
        for (int c = 0; c < cv.channels; ++c) {
          float* orow = out.plane(c) + std::size_t(y - cv.pad) * W + (R.x0 - cv.pad);
          const float* vrow = blk.value[std::size_t(c)].data() + std::size_t(y - R.y0) * R.w();
          if (plan.overlap_add)
            for (int x = 0; x < R.w(); ++x) orow[x] += vrow[x];
          else
            std::copy_n(vrow, R.w(), orow);
        }
      }
  }
}
// ---------------------------------------------------------------- low rank
// The linear model through the PSF basis: out_c = sum_k B_{c,k} * (I_c a_{c,k}(Psi(x))) over the
// reflect-padded canvas. Two layouts, chosen per image size by the transform cost model (never by
// a timing, so the bytes do not depend on the machine or the thread count):
//   frame  one transform per component over the whole canvas and one inverse per channel;
//          components in fixed groups of two are transformed in parallel and their partial sums
//          added in group order;
//   tiles  overlap-save output tiles of T x T, each reading its window (the tile plus the basis
//          radius on every side): per tile and channel, every component's transform and one
//          inverse, all in one task whose buffers stay in the core's cache. Costs the windows'
//          overlap, pays above ~1 MP and when the frame's few transforms would leave a core idle.
struct LowRankInputs {
  const PsfBasis& basis;
  const Canvas& cv;
  bool continuous;
  int nb;                             // bins of the Psi grid
  std::vector<std::uint16_t> cell;    // continuous: each canvas pixel's grid cell i (Psi in [i, i + 1])
  std::vector<float> frac;            // ... and its position u in the cell
};

// Component k of channel c's coefficient per bin (table, nb entries) and, for continuous Psi, the
// same with one sample of linear extrapolation at each end (2 p_0 - p_1, as
// PsfBasis::coefficients_at) at offset 1 (ext, nb + 3 entries).
void component_tables(const LowRankInputs& in, int c, int k, std::vector<float>& table, std::vector<float>& ext) {
  const int nb = in.nb;
  table.resize(std::size_t(nb));
  for (std::size_t b = 0; b < table.size(); ++b) table[b] = float(in.basis.coefficients(c, int(b))[k]);
  if (!in.continuous) return;
  ext.resize(std::size_t(nb) + 3);
  std::copy(table.begin(), table.end(), ext.begin() + 1);
  ext[0] = nb > 1 ? 2 * table[0] - table[1] : table[0];
  ext[std::size_t(nb) + 1] = nb > 1 ? 2 * table[std::size_t(nb) - 1] - table[std::size_t(nb) - 2] : table[0];
  ext[std::size_t(nb) + 2] = ext[std::size_t(nb) + 1];
}

// dst(x - win.x0, y - win.y0) = I_c(x, y) a_k(Psi(x, y)) over the canvas rectangle win (row stride `stride`).
void fill_weighted(const LowRankInputs& in, int c, const Rect& win, const std::vector<float>& table,
                   const std::vector<float>& ext, float* dst, int stride) {
  const Canvas& cv = in.cv;
  const float* plane = cv.plane(c);
  for (int y = win.y0; y < win.y1; ++y) {
    float* row = dst + std::size_t(y - win.y0) * stride - win.x0;
    const std::size_t o = std::size_t(y) * cv.w;
    if (in.continuous)
      for (int x = win.x0; x < win.x1; ++x) {
        // Catmull-Rom between samples i and i + 1 (PsfBasis::coefficients_at).
        float w[4];
        catmull_rom_weights(in.frac[o + x], w);
        const float* e = ext.data() + in.cell[o + x];
        row[x] = (w[0] * e[0] + w[1] * e[1] + w[2] * e[2] + w[3] * e[3]) * plane[o + x];
      }
    else
      for (int x = win.x0; x < win.x1; ++x) row[x] = table[std::size_t(cv.bin[o + x])] * plane[o + x];
  }
}

struct LowRankPlan {
  int tile = 0, nx = 0, ny = 0, tiles_x = 1, tiles_y = 1;  // tile 0: the whole frame
  double cost = 0;
};

// The cheaper layout by the transform cost model: `per_window` transforms (all components and
// the inverses) per window, in n log n units. Measured with bench_imaging's BM_LowRankLayout
// (thesis-kowa, R = 64, 0.5-4 MP): a tile task's window (<= 640^2) and its accumulator stay near
// the core's cache, so tiles cost n log n; the frame layout pays fft_cost's out-of-cache penalty and
// a quarter more for its partial spectra and their sum (at 0.5 MP it took 186 ms against 119 ms
// for two 512 tiles, where plain n log n predicts 0.93x). A forced side (tile_px > 0) is taken as
// it is; one at least the frame's size is the frame layout.
LowRankPlan plan_lowrank(int W, int H, int R, int per_window, int tile_px) {
  auto frame = [&] {
    LowRankPlan p;
    p.nx = fft_size(W + 2 * R), p.ny = fft_size(H + 2 * R);
    p.cost = 1.25 * per_window * fft_cost(p.nx, p.ny);
    return p;
  };
  auto tiled = [&](int T) {
    LowRankPlan p;
    p.tile = T;
    p.nx = p.ny = fft_size(T + 2 * R);
    p.tiles_x = (W + T - 1) / T, p.tiles_y = (H + T - 1) / T;
    const double n = double(p.nx) * p.ny;
    p.cost = double(p.tiles_x) * p.tiles_y * per_window * n * std::log2(n);
    return p;
  };
  if (tile_px > 0) return tile_px >= std::max(W, H) ? frame() : tiled(tile_px);
  LowRankPlan best = frame();
  for (int T : {128, 192, 256, 384, 512}) {
    if (T >= std::max(W, H)) break;
    const LowRankPlan p = tiled(T);
    if (p.cost < best.cost) best = p;
  }
  return best;
}

void lowrank_frame(const LowRankInputs& in, const LowRankPlan& plan, Image& out) {
  const PsfBasis& basis = in.basis;
  const Canvas& cv = in.cv;
  const int nc = cv.channels, pad = cv.pad, nx = plan.nx, ny = plan.ny;
  constexpr int kGroup = 2;
  struct Task {
    int c, k0, k1;
  };
  std::vector<Task> tasks;
  for (int c = 0; c < nc; ++c)
    for (int k0 = 0; k0 < basis.rank(c); k0 += kGroup) tasks.push_back({c, k0, std::min(basis.rank(c), k0 + kGroup)});
  const std::size_t ns = std::size_t(nx / 2 + 1) * ny;
  std::vector<std::vector<std::complex<float>>> partial(tasks.size());
  std::exception_ptr err;
#pragma omp parallel
  {
    std::unique_ptr<FftWorkspace> ws;
    std::vector<float> table, ext;
#pragma omp for schedule(dynamic, 1)
    for (int t = 0; t < int(tasks.size()); ++t) {
      try {
        if (!ws) ws = std::make_unique<FftWorkspace>(nx, ny);
        const Task& T = tasks[std::size_t(t)];
        auto& acc = partial[std::size_t(t)];
        acc.assign(ns, std::complex<float>(0, 0));
        float* re = ws->real();
        std::fill(re, re + ws->real_size(), 0.0f);
        for (int k = T.k0; k < T.k1; ++k) {
          component_tables(in, T.c, k, table, ext);
          fill_weighted(in, T.c, Rect{0, 0, cv.w, cv.h}, table, ext, re, nx);
          ws->forward(0);
          multiply_add(acc.data(), ws->spectrum(0), basis.spectrum(T.c, k, nx, ny)->data(), ns);
        }
      } catch (...) {
#pragma omp critical
        err = std::current_exception();
      }
    }
  }
  if (err) std::rethrow_exception(err);
  // Each channel's partial sums added in group order (deterministic), in parallel over the spectrum,
  // into the channel's first partial; then one inverse per channel.
  std::vector<std::size_t> first(std::size_t(nc), tasks.size());
  for (std::size_t t = tasks.size(); t-- > 0;) first[std::size_t(tasks[t].c)] = t;
  constexpr std::size_t kChunk = 8192;
#pragma omp parallel for schedule(static)
  for (std::size_t i0 = 0; i0 < ns; i0 += kChunk)
    for (int c = 0; c < nc; ++c) {
      if (first[std::size_t(c)] == tasks.size()) continue;
      std::complex<float>* acc = partial[first[std::size_t(c)]].data();
      for (std::size_t t = first[std::size_t(c)] + 1; t < tasks.size(); ++t)
        if (tasks[t].c == c)
          for (std::size_t i = i0; i < std::min(ns, i0 + kChunk); ++i) acc[i] += partial[t][i];
    }
#pragma omp parallel for schedule(static)
  for (int c = 0; c < nc; ++c) {
    try {
      FftWorkspace ws(nx, ny);
      std::complex<float>* acc = ws.spectrum(1);
      if (first[std::size_t(c)] < tasks.size()) std::copy_n(partial[first[std::size_t(c)]].data(), ns, acc);
      else std::fill(acc, acc + ns, std::complex<float>(0, 0));
      ws.inverse(1);
      float* o = out.plane(c);
      // The frame lies `pad` inside the canvas: transform index = canvas position, no wrap reaches it.
      for (int y = 0; y < out.height; ++y)
        std::copy_n(ws.real() + std::size_t(y + pad) * nx + pad, out.width, o + std::size_t(y) * out.width);
    } catch (...) {
#pragma omp critical
      err = std::current_exception();
    }
  }
  if (err) std::rethrow_exception(err);
}

void lowrank_tiles(const LowRankInputs& in, const LowRankPlan& plan, Image& out) {
  const PsfBasis& basis = in.basis;
  const Canvas& cv = in.cv;
  const int nc = cv.channels, R = cv.pad, T = plan.tile, nx = plan.nx, ny = plan.ny;
  const int ntiles = plan.tiles_x * plan.tiles_y;
  const std::size_t ns = std::size_t(nx / 2 + 1) * ny;
  // Tasks (tile, channel), the channels of larger rank first (longest first: two 512 tiles of a
  // 1024 x 512 frame are six tasks of 10-13 transforms, which in channel order leave a core idle
  // for the last two). Each task writes only its own tile of one plane: the order changes no byte.
  std::vector<int> order(static_cast<std::size_t>(nc));
  for (int c = 0; c < nc; ++c) order[std::size_t(c)] = c;
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return basis.rank(a) > basis.rank(b); });
  std::exception_ptr err;
#pragma omp parallel
  {
    std::unique_ptr<FftWorkspace> ws;
    std::vector<float> table, ext;
#pragma omp for schedule(dynamic, 1)
    for (int t = 0; t < ntiles * nc; ++t) {
      try {
        if (!ws) ws = std::make_unique<FftWorkspace>(nx, ny);
        const int tile = t % ntiles, c = order[std::size_t(t / ntiles)];
        // Output tile [x0, x0 + tw) x [y0, y0 + th) of the frame; its window on the canvas starts at
        // the same coordinates (canvas = frame + R) and is tw + 2R wide: transform index i + R is
        // output pixel x0 + i, and the kernel's reach (<= R) never wraps into it (nx >= T + 2R).
        const int x0 = (tile % plan.tiles_x) * T, y0 = (tile / plan.tiles_x) * T;
        const int tw = std::min(T, out.width - x0), th = std::min(T, out.height - y0);
        const Rect win{x0, y0, x0 + tw + 2 * R, y0 + th + 2 * R};
        float* re = ws->real();
        std::fill(re, re + ws->real_size(), 0.0f);
        std::complex<float>* acc = ws->spectrum(1);
        std::fill(acc, acc + ns, std::complex<float>(0, 0));
        for (int k = 0; k < basis.rank(c); ++k) {
          component_tables(in, c, k, table, ext);
          fill_weighted(in, c, win, table, ext, re, nx);
          ws->forward(0);
          multiply_add(acc, ws->spectrum(0), basis.spectrum(c, k, nx, ny)->data(), ns);
        }
        ws->inverse(1);
        float* o = out.plane(c);
        for (int y = 0; y < th; ++y)
          std::copy_n(ws->real() + std::size_t(y + R) * nx + R, tw, o + std::size_t(y0 + y) * out.width + x0);
      } catch (...) {
#pragma omp critical
        err = std::current_exception();
      }
    }
  }
  if (err) std::rethrow_exception(err);
}

Image lowrank_linear(const Image& rgb, const PsiMap& map, const PsfBasis& basis, bool continuous, int tile_px,
                     ImagingStats& st) {
  const int pad = basis.radius(), nc = rgb.channels;
  const Canvas cv = make_canvas(rgb, map, pad);
  LowRankInputs in{basis, cv, continuous, basis.optics().config().psi_count(), {}, {}};
  if (continuous) {
    const std::size_t n = std::size_t(cv.w) * cv.h;
    in.cell.resize(n);
    in.frac.resize(n);
    const CameraConfig& cfg = basis.optics().config();
    const int nb = in.nb;
    std::vector<int> xs(std::size_t(cv.w));
    for (int x = 0; x < cv.w; ++x) xs[std::size_t(x)] = reflect_index(x - pad, rgb.width);
#pragma omp parallel for schedule(static)
    for (int y = 0; y < cv.h; ++y) {
      const int sy = reflect_index(y - pad, rgb.height);
      for (int x = 0; x < cv.w; ++x) {
        const double psi = map.psi_continuous[std::size_t(sy) * rgb.width + std::size_t(xs[std::size_t(x)])];
        const double t = std::clamp((psi - cfg.psi_min) / cfg.psi_step, 0.0, double(nb - 1));
        const int i = std::max(0, std::min(int(std::floor(t)), nb - 2));
        in.cell[std::size_t(y) * cv.w + x] = std::uint16_t(i);
        in.frac[std::size_t(y) * cv.w + x] = nb > 1 ? float(t - i) : 0.0f;
      }
    }
  }
  int per_window = 0;
  for (int c = 0; c < nc; ++c) per_window += basis.rank(c) + 1;
  const LowRankPlan plan = plan_lowrank(rgb.width, rgb.height, pad, per_window, tile_px);
  Image out(rgb.width, rgb.height, rgb.channel_names, 0.0f);
  if (plan.tile == 0) lowrank_frame(in, plan, out);
  else lowrank_tiles(in, plan, out);
  st.algorithm = "lowrank";
  st.tile_px = plan.tile;
  st.tiles = plan.tiles_x * plan.tiles_y;
  st.tile_transforms = 0;
  for (int c = 0; c < nc; ++c) {
    st.tile_transforms += (long long)(st.tiles) * basis.rank(c);
    st.lowrank_components += basis.rank(c);
    st.lowrank_bound = std::max(st.lowrank_bound, continuous ? basis.continuous_error(c) : basis.bound(c));
  }
  return out;
}
}  // namespace

Image form_coded_image(const Image& rgb, const PsiMap& map, PsfCache& psfs, const ImagingOptions& opt,
                       ImagingStats* stats) {
  check_inputs(rgb, map, psfs.optics());
  if (opt.continuous_psi && !(opt.lowrank_tolerance > 0))
    throw UsageError("coded image: continuous Psi needs the low-rank PSF basis (a tolerance > 0)");
  if (opt.lowrank_tolerance > 0) {
    if (opt.model != BlurModel::Linear)
      throw UsageError("coded image: the low-rank PSF basis serves the linear model only");
    if (map.psi_continuous.size() != map.bin.size() && opt.continuous_psi)
      throw UsageError("coded image: the Psi map has no continuous Psi");
    const auto t0 = Clock::now();
    const PsfBasis& basis = psfs.basis(opt.lowrank_tolerance);
    const double psf_s = since(t0);
    const auto t1 = Clock::now();
    ImagingStats st;
    Image out = lowrank_linear(rgb, map, basis, opt.continuous_psi, opt.tile_px, st);
    st.occupied_bins = int(map.occupied_bins().size());
    st.pad_px = basis.radius();
    st.psf_seconds = psf_s;
    st.blur_seconds = since(t1);
    if (stats) *stats = st;
    return out;
  }
  if (rgb.channels > FftWorkspace::kSlots - 4) throw UsageError("coded image: too many channels");
  if (opt.occlusion_group_bins < 1)
    throw UsageError("coded image: occlusion_group_bins must be at least 1, got " + std::to_string(opt.occlusion_group_bins));
  const auto t0 = Clock::now();
  const std::vector<int> bins = map.occupied_bins();
  psfs.prepare(bins);
  int pad = 0;
  for (int b : bins) pad = std::max(pad, psfs.radius(b));
  const double psf_s = since(t0);

  const auto t1 = Clock::now();
  const Canvas cv = make_canvas(rgb, map, pad);
  // Bounding boxes of every bin on the canvas.
  const int nb = int(map.histogram.size());
  std::vector<Rect> bbox(nb, Rect{cv.w, cv.h, 0, 0});
#pragma omp parallel
  {
    std::vector<Rect> mine(nb, Rect{cv.w, cv.h, 0, 0});
#pragma omp for schedule(static) nowait
    for (int y = 0; y < cv.h; ++y)
      for (int x = 0; x < cv.w; ++x) {
        Rect& r = mine[cv.bin[std::size_t(y) * cv.w + x]];
        r.x0 = std::min(r.x0, x);
        r.y0 = std::min(r.y0, y);
        r.x1 = std::max(r.x1, x + 1);
        r.y1 = std::max(r.y1, y + 1);
      }
#pragma omp critical
    for (int b = 0; b < nb; ++b) {  // min and max: the same boxes in any merge order
      Rect& r = bbox[std::size_t(b)];
      const Rect& m = mine[std::size_t(b)];
      r = {std::min(r.x0, m.x0), std::min(r.y0, m.y0), std::max(r.x1, m.x1), std::max(r.y1, m.y1)};
    }
  }
  struct Layer {
    int bin, radius;
    Rect bbox, region;
  };
  std::vector<Layer> layers;  // back (low Psi) to front
  for (int b : bins) {
    const int r = psfs.radius(b);
    const Rect region = intersect(dilate(bbox[b], r), cv.frame());
    if (!region.empty()) layers.push_back({b, r, intersect(bbox[b], dilate(region, r)), region});
  }

  // The cheaper algorithm by the cost model (imaging.h), unless one is asked for.
  const bool occl_model = opt.model == BlurModel::Occlusion && layers.size() > 1;
  ImagingOptions eff = opt;
  if (!occl_model) eff.model = BlurModel::Linear;
  std::vector<Rect> lb;
  std::vector<int> lr;
  for (const auto& L : layers) lb.push_back(L.bbox), lr.push_back(L.radius);
  const double cost_layers = layers_cost(lb, lr, occl_model);
  TilePlan best;
  best.cost = -1;
  if (opt.algorithm != ImagingAlgorithm::Layers && layers.size() > 1) {
    std::vector<int> sides;
    if (opt.tile_px > 0) sides = {opt.tile_px};
    else sides = {64, 96, 128, 192, 256, 384, 512, std::max(rgb.width, rgb.height)};
    // Every side planned in parallel, the cheapest taken in the list's order (ties: the first).
    std::vector<TilePlan> plans(sides.size());
#pragma omp parallel for schedule(dynamic, 1)
    for (int i = 0; i < int(sides.size()); ++i) plans[std::size_t(i)] = plan_tiles(cv, sides[std::size_t(i)], nb, eff);
    for (auto& p : plans)
      if (best.cost < 0 || p.cost < best.cost) best = std::move(p);
  }
  const bool grouped = occl_model && opt.occlusion_group_bins > 1;
  if (grouped && opt.algorithm == ImagingAlgorithm::Layers)
    throw UsageError("coded image: the grouped occlusion model (occlusion_group_bins > 1) runs on the tiles algorithm only");
  const bool use_tiles = best.cost >= 0 && (opt.algorithm == ImagingAlgorithm::Tiles || grouped || best.cost < cost_layers);
  if (grouped) {
    // Per group, the occupied bin nearest its middle (frame-wide, so every tile agrees; its kernel
    // fits the padding).
    const int G = opt.occlusion_group_bins;
    best.group_ref.assign(std::size_t(nb / G + 1), -1);
    for (int b : bins) {
      int& r = best.group_ref[std::size_t(b / G)];
      const double mid = (b / G) * G + (G - 1) / 2.0;
      if (r < 0 || std::fabs(b - mid) < std::fabs(r - mid)) r = b;
    }
  }
  if (use_tiles) {
    Image out(rgb.width, rgb.height, rgb.channel_names, 0.0f);
    TileStats ts;
    run_tiles(cv, best, rgb.width, psfs, eff, out, ts);
    if (stats) {
      *stats = ImagingStats{};
      stats->occupied_bins = int(bins.size());
      stats->pad_px = pad;
      stats->psf_seconds = psf_s;
      stats->blur_seconds = since(t1);
      stats->algorithm = "tiles";
      stats->tile_px = best.tile;
      stats->tiles = best.tiles_x * best.tiles_y;
      stats->tile_transforms = ts.transforms;
      stats->scattered_pixels = ts.scattered;
    }
    return out;
  }

  Image out(rgb.width, rgb.height, rgb.channel_names, 0.0f);
  // One layer: nothing occludes, E = h * 1 = 1, and the occlusion model is the linear one.
  ImagingOptions o2 = opt;
  if (layers.size() == 1) o2.model = BlurModel::Linear;
  const bool occl = o2.model == BlurModel::Occlusion;
  int fft_layers = 0;
  const int batch = std::max(2, 2 * thread_count());
  for (int b0 = 0; b0 < int(layers.size()); b0 += batch) {
    const int n = std::min(batch, int(layers.size()) - b0);
    std::vector<LayerResult> res(n);
    std::vector<char> fft(n, 0);
    std::exception_ptr err;
#pragma omp parallel for schedule(dynamic, 1)
    for (int i = 0; i < n; ++i) {
      try {
        const Layer& L = layers[b0 + i];
        bool used = false;
        res[i] = compute_layer(cv, L.bin, L.bbox, L.region, L.radius, psfs.kernels(L.bin), o2, used);
        fft[i] = used;
      } catch (...) {
#pragma omp critical
        err = std::current_exception();
      }
    }
    if (err) std::rethrow_exception(err);
    // Accumulate in layer order (back to front): deterministic whatever the thread count.
    for (int i = 0; i < n; ++i) {
      fft_layers += fft[i];
      const Rect& R = res[i].region;
      for (int c = 0; c < rgb.channels; ++c) {
        float* o = out.plane(c);
        const auto& v = res[i].value[c];
        for (int y = R.y0; y < R.y1; ++y) {
          float* orow = o + std::size_t(y - pad) * rgb.width + (R.x0 - pad);
          const float* vrow = v.data() + std::size_t(y - R.y0) * R.w();
          if (occl) {
            const float* arow = res[i].alpha[c].data() + std::size_t(y - R.y0) * R.w();
            for (int x = 0; x < R.w(); ++x) orow[x] = vrow[x] + (1.0f - arow[x]) * orow[x];
          } else {
            for (int x = 0; x < R.w(); ++x) orow[x] += vrow[x];
          }
        }
      }
    }
  }
  if (stats) {
    stats->algorithm = "layers";
    stats->occupied_bins = int(bins.size());
    stats->fft_layers = fft_layers;
    stats->direct_layers = int(layers.size()) - fft_layers;
    stats->pad_px = pad;
    stats->psf_seconds = psf_s;
    stats->blur_seconds = since(t1);
  }
  return out;
}

Image coded_image_brute_linear(const Image& rgb, const PsiMap& map, PsfCache& psfs) {
  check_inputs(rgb, map, psfs.optics());
  const std::vector<int> bins = map.occupied_bins();
  psfs.prepare(bins);
  int pad = 0;
  for (int b : bins) pad = std::max(pad, psfs.radius(b));
  const Canvas cv = make_canvas(rgb, map, pad);
  const int W = rgb.width, H = rgb.height;
  std::vector<double> acc(std::size_t(W) * H * rgb.channels, 0.0);
  // Scatter every canvas pixel's light through the PSF of its own depth.
  for (int qy = 0; qy < cv.h; ++qy)
    for (int qx = 0; qx < cv.w; ++qx) {
      const std::size_t q = std::size_t(qy) * cv.w + qx;
      const auto& ks = psfs.kernels(cv.bin[q]);
      for (int c = 0; c < rgb.channels; ++c) {
        const double v = cv.plane(c)[q];
        const Kernel& k = ks[c];
        const int r = k.size / 2;
        for (int dy = -r; dy <= r; ++dy) {
          const int py = qy + dy - pad;
          if (py < 0 || py >= H) continue;
          for (int dx = -r; dx <= r; ++dx) {
            const int px = qx + dx - pad;
            if (px < 0 || px >= W) continue;
            acc[(std::size_t(c) * H + py) * W + px] += v * k.at(dx + r, dy + r);
          }
        }
      }
    }
  Image out(W, H, rgb.channel_names);
  for (std::size_t i = 0; i < acc.size(); ++i) out.data[i] = float(acc[i]);
  return out;
}

Image coded_image_plain_linear(const Image& rgb, const PsiMap& map, PsfCache& psfs) {
  check_inputs(rgb, map, psfs.optics());
  const int nb = psfs.optics().config().psi_count();
  std::vector<int> all(nb);
  for (int k = 0; k < nb; ++k) all[k] = k;
  psfs.prepare(all);
  int pad = 0;
  for (int b : all) pad = std::max(pad, psfs.radius(b));
  const Canvas cv = make_canvas(rgb, map, pad);
  const int W = rgb.width, H = rgb.height, nc = rgb.channels;
  const Rect frame = cv.frame(), win{0, 0, cv.w, cv.h};
  Image out(W, H, rgb.channel_names, 0.0f);
  std::exception_ptr err;
  // Parallel over channels only (each sums its layers in order), as a plain implementation would.
#pragma omp parallel for schedule(static)
  for (int c = 0; c < nc; ++c) {
    try {
      FftWorkspace ws(fft_size(cv.w), fft_size(cv.h));  // the frame lies `pad` inside: no wrap reaches it
      std::vector<float> layer(std::size_t(cv.w) * cv.h), res;
      float* o = out.plane(c);
      for (int k = 0; k < nb; ++k) {
        for (std::size_t i = 0; i < layer.size(); ++i) layer[i] = cv.bin[i] == k ? cv.plane(c)[i] : 0.0f;
        load_window(ws, layer, win);
        ws.forward(0);
        load_kernel_into(ws, psfs.kernels(k)[c]);
        ws.forward(1);
        auto* a = ws.spectrum(0);
        const auto* h = ws.spectrum(1);
        for (std::size_t i = 0; i < ws.spectrum_size(); ++i) a[i] *= h[i];
        ws.inverse(0);
        read_region(ws, win, frame, res);
        for (std::size_t i = 0; i < res.size(); ++i) o[i] += res[i];
      }
    } catch (...) {
#pragma omp critical
      err = std::current_exception();
    }
  }
  if (err) std::rethrow_exception(err);
  return out;
}

}  // namespace phasebench::simulate
