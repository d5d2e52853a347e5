#include "phasebench/simulate/imaging.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <memory>
#include <omp.h>

#include "phasebench/core/error.h"
#include "phasebench/core/parallel.h"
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
  for (float v : rgb.data)
    if (!std::isfinite(v)) throw UsageError("coded image: the RGB image holds NaN or infinite values");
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
// Output tiles of side T (frame coordinates); each reads the canvas window of its region plus the
// largest kernel radius `pad` on every side, and is transformed at one size (nx, ny) for all tiles,
// so the kernels' spectra are shared.
struct TilePlan {
  int tile = 0, nx = 0, ny = 0, tiles_x = 0, tiles_y = 0;
  double cost = 0;
  // Per tile: (bin, pixels in the window), bins ascending.
  std::vector<std::vector<std::pair<int, int>>> bins;
};

double fft_cost(int nx, int ny) { return double(nx) * ny * std::log2(double(nx) * ny); }

TilePlan plan_tiles(const Canvas& cv, int W, int H, int T, int pad, int nbins, const ImagingOptions& opt) {
  TilePlan p;
  p.tile = T;
  p.tiles_x = (W + T - 1) / T;
  p.tiles_y = (H + T - 1) / T;
  p.nx = fft_size(std::min(T, W) + 2 * pad);
  p.ny = fft_size(std::min(T, H) + 2 * pad);
  const bool occl = opt.model == BlurModel::Occlusion;
  const double unit = fft_cost(p.nx, p.ny);
  std::vector<int> count(std::size_t(nbins), 0);
  int kernel_area = (2 * pad + 1) * (2 * pad + 1);
  std::vector<int> used(std::size_t(nbins), 0);
  for (int ty = 0; ty < p.tiles_y; ++ty)
    for (int tx = 0; tx < p.tiles_x; ++tx) {
      const int x0 = tx * T, y0 = ty * T, x1 = std::min(W, x0 + T) + 2 * pad, y1 = std::min(H, y0 + T) + 2 * pad;
      std::fill(count.begin(), count.end(), 0);
      for (int y = y0; y < y1; ++y) {
        const int* row = cv.bin.data() + std::size_t(y) * cv.w;
        for (int x = x0; x < x1; ++x) ++count[std::size_t(row[x])];
      }
      std::vector<std::pair<int, int>> present;
      for (int b = 0; b < nbins; ++b)
        if (count[std::size_t(b)]) present.push_back({b, count[std::size_t(b)]}), used[std::size_t(b)] = 1;
      // Linear: one forward transform per channel and large bin, one inverse per channel; small bins
      // scattered (kernel-area multiply-adds per pixel, about 0.4 of an n log n unit each).
      // Occlusion: per bin the mask and three colours forward, three inverses per channel.
      if (present.size() == 1)
        p.cost += 6 * unit;
      else if (occl)
        p.cost += double(present.size()) * 13 * unit;
      else {
        for (const auto& [b, n] : present)
          p.cost += n <= opt.scatter_max_pixels ? 3.0 * n * kernel_area * 0.4 : 3 * unit;
        p.cost += 3 * unit;
      }
      p.bins.push_back(std::move(present));
    }
  for (int u : used) p.cost += u ? 3 * unit : 0;  // kernel spectra (cached after the first image)
  return p;
}

// The cost of the layers algorithm in the same units.
double layers_cost(const std::vector<Rect>& bboxes, const std::vector<int>& radii, bool occl) {
  double c = 0;
  for (std::size_t i = 0; i < bboxes.size(); ++i) {
    const int r = radii[i];
    const double u = occl ? fft_cost(fft_size(bboxes[i].w() + 2 * r), fft_size(bboxes[i].h() + 2 * r))
                          : fft_cost(fft_size(bboxes[i].w() + 2 * r), fft_size(bboxes[i].h() + 2 * r));
    c += (occl ? 17 : 9) * u;
  }
  return c;
}

struct TileStats {
  long long transforms = 0, scattered = 0;
};

// One tile of the linear model: out(region) = sum over bins of h_b * (I M_b), products summed in
// the frequency domain, small bins scattered into a spatial accumulator.
void linear_tile(const Canvas& cv, const TilePlan& plan, int tx, int ty, int W, int H, PsfCache& psfs,
                 const std::vector<std::pair<int, int>>& present, const ImagingOptions& opt, FftWorkspace& ws, Image& out,
                 TileStats& st) {
  const int pad = cv.pad, T = plan.tile;
  const Rect region{tx * T, ty * T, std::min(W, tx * T + T), std::min(H, ty * T + T)};  // frame coordinates
  const Rect win{region.x0, region.y0, region.x1 + 2 * pad, region.y1 + 2 * pad};       // canvas coordinates
  const std::size_t ns = ws.spectrum_size();
  const int rw = region.w(), rh = region.h();
  std::vector<double> spatial;
  for (int c = 0; c < cv.channels; ++c) {
    std::complex<float>* acc = ws.spectrum(1);
    std::fill(acc, acc + ns, std::complex<float>(0, 0));
    bool any_fft = false;
    spatial.assign(std::size_t(rw) * rh, 0.0);
    const float* plane = cv.plane(c);
    for (const auto& [b, n] : present) {
      if (n <= opt.scatter_max_pixels && present.size() > 1) {
        // Scatter: out(p) += I(q) h(p - q) for each pixel q of the bin, p in the region.
        const Kernel& k = psfs.kernels(b)[std::size_t(c)];
        const int r = k.size / 2;
        for (int y = win.y0; y < win.y1; ++y)
          for (int x = win.x0; x < win.x1; ++x) {
            const std::size_t q = std::size_t(y) * cv.w + x;
            if (cv.bin[q] != b) continue;
            const double v = plane[q];
            if (c == 0) ++st.scattered;
            // Output pixel (px, py) in frame coordinates is canvas (px + pad, py + pad).
            for (int dy = -r; dy <= r; ++dy) {
              const int py = y + dy - pad;
              if (py < region.y0 || py >= region.y1) continue;
              double* srow = spatial.data() + std::size_t(py - region.y0) * rw;
              const double* krow = k.v.data() + std::size_t(dy + r) * k.size + r;
              for (int dx = -r; dx <= r; ++dx) {
                const int px = x + dx - pad;
                if (px < region.x0 || px >= region.x1) continue;
                srow[px - region.x0] += v * krow[dx];
              }
            }
          }
        continue;
      }
      float* re = ws.real();
      std::fill(re, re + ws.real_size(), 0.0f);
      for (int y = win.y0; y < win.y1; ++y) {
        const std::size_t o = std::size_t(y) * cv.w;
        float* dst = re + std::size_t(y - win.y0) * ws.nx();
        for (int x = win.x0; x < win.x1; ++x)
          if (cv.bin[o + x] == b) dst[x - win.x0] = plane[o + x];
      }
      ws.forward(0);
      if (c == 0) ++st.transforms;
      const auto spec = psfs.spectrum(b, c, ws.nx(), ws.ny());
      const std::complex<float>* x = ws.spectrum(0);
      const std::complex<float>* h = spec->data();
      for (std::size_t i = 0; i < ns; ++i) acc[i] += x[i] * h[i];
      any_fft = true;
    }
    float* o = out.plane(c);
    if (any_fft) ws.inverse(1);
    for (int y = 0; y < rh; ++y) {
      // The region lies `pad` inside the window: transform index (x + pad, y + pad).
      const float* row = ws.real() + std::size_t(y + pad) * ws.nx() + pad;
      const double* srow = spatial.data() + std::size_t(y) * rw;
      float* orow = o + std::size_t(region.y0 + y) * W + region.x0;
      for (int x = 0; x < rw; ++x) orow[x] = float((any_fft ? double(row[x]) : 0.0) + srow[x]);
    }
  }
}

// One tile of the occlusion model: bins back to front, each blurred colour and alpha normalised by
// the blurred cumulative alpha E_b = h_b * (M_1 + ... + M_b) (its spectrum a running sum), then
// composited front over back.
void occlusion_tile(const Canvas& cv, const TilePlan& plan, int tx, int ty, int W, int H, PsfCache& psfs,
                    const std::vector<std::pair<int, int>>& present, const ImagingOptions& opt, FftWorkspace& ws, Image& out,
                    TileStats& st) {
  const int pad = cv.pad, T = plan.tile;
  const Rect region{tx * T, ty * T, std::min(W, tx * T + T), std::min(H, ty * T + T)};
  const Rect win{region.x0, region.y0, region.x1 + 2 * pad, region.y1 + 2 * pad};
  const std::size_t ns = ws.spectrum_size();
  const int rw = region.w(), rh = region.h(), nc = cv.channels;
  enum { kScratch = 0, kMask = 1, kCum = 2, kColour = 3, kProduct = 4 };
  std::complex<float>* cum = ws.spectrum(kCum);
  std::fill(cum, cum + ns, std::complex<float>(0, 0));
  std::vector<std::vector<float>> comp(std::size_t(nc), std::vector<float>(std::size_t(rw) * rh, 0.0f));
  std::vector<float> value(comp[0].size()), ba(comp[0].size());
  auto load_masked = [&](int b, const float* plane) {
    float* re = ws.real();
    std::fill(re, re + ws.real_size(), 0.0f);
    for (int y = win.y0; y < win.y1; ++y) {
      const std::size_t o = std::size_t(y) * cv.w;
      float* dst = re + std::size_t(y - win.y0) * ws.nx();
      for (int x = win.x0; x < win.x1; ++x)
        if (cv.bin[o + x] == b) dst[x - win.x0] = plane ? plane[o + x] : 1.0f;
    }
  };
  auto inverse_product = [&](const std::complex<float>* a, const std::complex<float>* h, std::vector<float>& dst) {
    std::complex<float>* p = ws.spectrum(kProduct);
    for (std::size_t i = 0; i < ns; ++i) p[i] = a[i] * h[i];
    ws.inverse(kProduct);
    for (int y = 0; y < rh; ++y)
      std::copy_n(ws.real() + std::size_t(y + pad) * ws.nx() + pad, rw, dst.data() + std::size_t(y) * rw);
  };
  for (const auto& [b, n] : present) {
    (void)n;
    load_masked(b, nullptr);
    ws.forward(kMask);
    ++st.transforms;
    const std::complex<float>* mask = ws.spectrum(kMask);
    for (std::size_t i = 0; i < ns; ++i) cum[i] += mask[i];
    for (int c = 0; c < nc; ++c) {
      const auto spec = psfs.spectrum(b, c, ws.nx(), ws.ny());
      load_masked(b, cv.plane(c));
      ws.forward(kColour);
      inverse_product(ws.spectrum(kColour), spec->data(), value);
      inverse_product(mask, spec->data(), ba);
      std::vector<float>& e = comp[std::size_t(c)];  // composite so far; E goes in a scratch below
      std::vector<float> bc(value.size());
      inverse_product(cum, spec->data(), bc);
      for (std::size_t i = 0; i < value.size(); ++i) {
        const float ei = bc[i];
        if (ei > float(opt.min_blurred_alpha)) {
          const float a = std::clamp(ba[i] / ei, 0.0f, 1.0f);
          e[i] = value[i] / ei + (1.0f - a) * e[i];
        }
      }
    }
  }
  for (int c = 0; c < nc; ++c) {
    float* o = out.plane(c);
    for (int y = 0; y < rh; ++y) std::copy_n(comp[std::size_t(c)].data() + std::size_t(y) * rw, rw, o + std::size_t(region.y0 + y) * W + region.x0);
  }
}

void run_tiles(const Canvas& cv, const TilePlan& plan, int W, int H, PsfCache& psfs, const ImagingOptions& opt, Image& out,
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
  std::vector<TileStats> st(std::size_t(std::max(1, thread_count())));
#pragma omp parallel
  {
    std::unique_ptr<FftWorkspace> ws;
    TileStats mine;
#pragma omp for schedule(dynamic, 1)
    for (int i = 0; i < n; ++i) {
      try {
        if (!ws) ws = std::make_unique<FftWorkspace>(plan.nx, plan.ny);
        const auto& present = plan.bins[std::size_t(i)];
        const int tx = i % plan.tiles_x, ty = i / plan.tiles_x;
        if (opt.model == BlurModel::Occlusion && present.size() > 1)
          occlusion_tile(cv, plan, tx, ty, W, H, psfs, present, opt, *ws, out, mine);
        else
          linear_tile(cv, plan, tx, ty, W, H, psfs, present, opt, *ws, out, mine);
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
}
}  // namespace

Image form_coded_image(const Image& rgb, const PsiMap& map, PsfCache& psfs, const ImagingOptions& opt,
                       ImagingStats* stats) {
  check_inputs(rgb, map, psfs.optics());
  if (rgb.channels > FftWorkspace::kSlots - 4) throw UsageError("coded image: too many channels");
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
  for (int y = 0; y < cv.h; ++y)
    for (int x = 0; x < cv.w; ++x) {
      Rect& r = bbox[cv.bin[std::size_t(y) * cv.w + x]];
      r.x0 = std::min(r.x0, x);
      r.y0 = std::min(r.y0, y);
      r.x1 = std::max(r.x1, x + 1);
      r.y1 = std::max(r.y1, y + 1);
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
    for (int T : sides) {
      TilePlan p = plan_tiles(cv, rgb.width, rgb.height, T, pad, nb, eff);
      if (best.cost < 0 || p.cost < best.cost) best = std::move(p);
    }
  }
  const bool use_tiles = best.cost >= 0 && (opt.algorithm == ImagingAlgorithm::Tiles || best.cost < cost_layers);
  if (use_tiles) {
    Image out(rgb.width, rgb.height, rgb.channel_names, 0.0f);
    TileStats ts;
    run_tiles(cv, best, rgb.width, rgb.height, psfs, eff, out, ts);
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
