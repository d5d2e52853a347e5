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
void load_kernel(FftWorkspace& ws, const Kernel& k) {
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
      load_kernel(w, ks[c]);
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
        load_kernel(ws, psfs.kernels(k)[c]);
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
