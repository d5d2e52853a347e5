#include "phasebench/methods/lista/restore.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>

#include "phasebench/core/error.h"
#include "phasebench/core/parallel.h"
#include "phasebench/methods/sparse/patches.h"
#include "phasebench/simulate/sensor.h"

namespace phasebench::lista {

Image pad_mosaic(const Image& raw, int min_side) {
  if (raw.width < 2 || raw.height < 2)
    throw UsageError("LISTA: the raw image must be at least 2 x 2 pixels (one of each CFA site)");
  auto side = [&](int n) {
    int m = std::max(n, min_side);
    return m + (m % 2);
  };
  const int w = side(raw.width), h = side(raw.height);
  if (w == raw.width && h == raw.height) return raw;
  // Index i past the end copies i - 2 (the same CFA colour), repeatedly.
  auto src = [](int i, int n) {
    while (i >= n) i -= 2;
    return i;
  };
  Image out(w, h, 1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) out.at(x, y, 0) = raw.at(src(x, raw.width), src(y, raw.height), 0);
  return out;
}

RawPatches raw_patches(const Image& raw, simulate::Cfa cfa, const std::vector<std::pair<int, int>>& origins, int p) {
  const std::vector<int> colours = sparse::patch_cfa_colours(cfa, 0, 0, p);
  int n[3] = {0, 0, 0};
  for (int c : colours) ++n[c];
  RawPatches r{Eigen::MatrixXf(p * p, Eigen::Index(origins.size())), Eigen::MatrixXf::Zero(3, Eigen::Index(origins.size()))};
  const Eigen::Index count = Eigen::Index(origins.size());
  for (const auto& [x0, y0] : origins)
    if ((x0 | y0) & 1 || x0 < 0 || y0 < 0 || x0 + p > raw.width || y0 + p > raw.height)
      throw Error("LISTA: patch origin off CFA phase 0 or outside the image");
#pragma omp parallel for schedule(static)
  for (Eigen::Index j = 0; j < count; ++j) {
    const auto [x0, y0] = origins[std::size_t(j)];
    double dc[3] = {0, 0, 0};
    for (int y = 0; y < p; ++y)
      for (int x = 0; x < p; ++x) dc[colours[std::size_t(y * p + x)]] += raw.at(x0 + x, y0 + y, 0);
    for (int c = 0; c < 3; ++c) r.dc(c, j) = n[c] ? float(dc[c] / n[c]) : 0.0f;
    for (int y = 0; y < p; ++y)
      for (int x = 0; x < p; ++x)
        r.y(y * p + x, j) = raw.at(x0 + x, y0 + y, 0) - r.dc(colours[std::size_t(y * p + x)], j);
  }
  return r;
}

Eigen::MatrixXf calibration_patches(const Image& raw, int patch, simulate::Cfa cfa) {
  const Image padded = pad_mosaic(raw, patch);
  return raw_patches(padded, cfa, sparse::patch_grid(padded.width, padded.height, patch, 8), patch).y;
}

namespace {
// Adds float patches (channel-major columns) into the sums, in order, each pixel weighted by `window` (p * p).
void accumulate(Image& sum, Image& weight, const Eigen::MatrixXf& x, const sparse::Origins& origins, int p,
                const std::vector<float>& window) {
  const int p2 = p * p;
  for (std::size_t i = 0; i < origins.size(); ++i) {
    const auto [x0, y0] = origins[i];
    const float* col = x.col(Eigen::Index(i)).data();
    for (int c = 0; c < 3; ++c)
      for (int y = 0; y < p; ++y) {
        float* row = &sum.at(x0, y0 + y, c);
        const float* src = col + c * p2 + y * p;
        const float* w = window.data() + y * p;
        for (int xx = 0; xx < p; ++xx) row[xx] += w[xx] * src[xx];
      }
    for (int y = 0; y < p; ++y) {
      float* row = &weight.at(x0, y0 + y, 0);
      const float* w = window.data() + y * p;
      for (int xx = 0; xx < p; ++xx) row[xx] += w[xx];
    }
  }
}
}  // namespace

Image restore_lista(const Image& raw_in, const Network& net, simulate::Cfa cfa, const RestoreOptions& opt,
                    RestoreStats* stats, const Forward& forward) {
  const auto t0 = std::chrono::steady_clock::now();
  if (raw_in.channels != 1) throw UsageError("restore: the raw image must have one channel (a Bayer mosaic)");
  if (opt.stride < 2 || opt.stride % 2) throw UsageError("restore: LISTA stride must be even (2, 4, ...)");
  if (opt.chunk < 1) throw UsageError("restore: chunk must be >= 1");
  for (float v : raw_in.data)
    if (!std::isfinite(v)) throw UsageError("restore: the raw image contains NaN or inf");
  if (net.provenance.contains("cfa") && net.provenance["cfa"].get<std::string>() != simulate::to_string(cfa))
    throw UsageError("restore: the LISTA model was trained for CFA " + net.provenance["cfa"].get<std::string>() +
                     ", the camera has " + simulate::to_string(cfa));
  const int p = net.patch, p2 = p * p;
  const Image raw = pad_mosaic(raw_in, p);
  const sparse::Origins all = sparse::patch_grid(raw.width, raw.height, p, opt.stride);
  Eigen::MatrixXf to_rgb;  // maps the decoder output to an RGB patch
  if (net.output == Output::YCbCr422) to_rgb = ycbcr422_to_rgb(p).cast<float>();
  Image sum(raw.width, raw.height, 3), weight(raw.width, raw.height, 1);
  const std::vector<float> window = sparse::patch_window(p, opt.window_sigma_px);
  // Chunks go to the threads whole (each with a single-threaded BLAS: on two cores this beats one
  // GEMM split in two), a wave of one chunk per thread at a time; the chunks are then accumulated in
  // order, so the bytes do not depend on the thread count.
  const std::size_t chunk = std::size_t(opt.chunk), chunks = (all.size() + chunk - 1) / chunk;
  const int threads = std::max(1, thread_count());
  const BlasSingleThread blas_guard;
  for (std::size_t wave = 0; wave < chunks; wave += std::size_t(threads)) {
    const std::size_t in_wave = std::min(std::size_t(threads), chunks - wave);
    std::vector<Eigen::MatrixXf> xs(in_wave);
    std::vector<std::exception_ptr> errors(in_wave);
#pragma omp parallel for schedule(static, 1) num_threads(threads)
    for (std::size_t k = 0; k < in_wave; ++k) {
      try {
        const std::size_t begin = (wave + k) * chunk;
        const sparse::Origins o(all.begin() + long(begin), all.begin() + long(std::min(all.size(), begin + chunk)));
        const RawPatches rp = raw_patches(raw, cfa, o, p);
        Eigen::MatrixXf x = forward ? forward(rp.y) : lista_forward(net, rp.y);
        if (x.rows() != net.outputs() || x.cols() != rp.y.cols()) throw Error("LISTA: forward pass returned the wrong shape");
        if (net.output == Output::YCbCr422) x = (to_rgb * x).eval();
        for (Eigen::Index j = 0; j < x.cols(); ++j)
          for (int c = 0; c < 3; ++c) x.col(j).segment(c * p2, p2).array() += rp.dc(c, j);
        xs[k] = std::move(x);
      } catch (...) {
        errors[k] = std::current_exception();
      }
    }
    for (const auto& e : errors)
      if (e) std::rethrow_exception(e);
    for (std::size_t k = 0; k < in_wave; ++k) {
      const std::size_t begin = (wave + k) * chunk;
      const sparse::Origins o(all.begin() + long(begin), all.begin() + long(std::min(all.size(), begin + chunk)));
      accumulate(sum, weight, xs[k], o, p, window);
    }
  }
  const Image full = sparse::average_patches(sum, weight);
  Image out(raw_in.width, raw_in.height, 3);
  for (int c = 0; c < 3; ++c)
    for (int y = 0; y < out.height; ++y)
      for (int x = 0; x < out.width; ++x) out.at(x, y, c) = std::clamp(full.at(x, y, c), 0.0f, 1.0f);
  if (stats) {
    stats->patches = all.size();
    stats->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  return out;
}

}  // namespace phasebench::lista
