#include "phasebench/methods/fcn/network.h"

#include <chrono>
#include <cmath>
#include <limits>

#include "phasebench/core/atomic_file.h"
#include "phasebench/core/error.h"
#include "phasebench/core/json_fields.h"
#include "phasebench/core/parallel.h"
#include "phasebench/core/paths.h"
#include "phasebench/core/sha256.h"

namespace phasebench::fcn {
namespace fs = std::filesystem;
using nlohmann::json;
namespace nn = torch::nn;

json NetSpec::to_json() const { return {{"widths", widths}, {"class_psi", class_psi}}; }

NetSpec NetSpec::from_json(const json& j) {
  JsonFields f(j, "network");
  NetSpec s;
  std::vector<double> w = f.numbers("widths", 1, 1024, std::vector<double>{16, 32, 64, 64});
  if (w.size() != 4) config_fail("network.widths", "needs four widths (the stride-2 blocks)");
  s.widths.clear();
  for (double v : w) {
    if (v != std::floor(v)) config_fail("network.widths", "must be integers");
    s.widths.push_back(int(v));
  }
  s.class_psi = f.numbers("class_psi", -100, 100, std::vector<double>{-4, -3, -2, -1, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10});
  if (s.class_psi.size() < 2) config_fail("network.class_psi", "needs at least two classes");
  for (std::size_t i = 1; i < s.class_psi.size(); ++i)
    if (!(s.class_psi[i] > s.class_psi[i - 1])) config_fail("network.class_psi", "must increase");
  f.finish();
  return s;
}

DepthNetImpl::DepthNetImpl(NetSpec spec) : spec_(std::move(spec)) {
  const auto& w = spec_.widths;
  nn::Sequential b;
  auto block = [&](int in, int out, int k, int pad) {
    b->push_back(nn::Conv2d(nn::Conv2dOptions(in, out, k).stride(2).padding(pad).bias(false)));
    b->push_back(nn::BatchNorm2d(out));
    b->push_back(nn::ReLU());
  };
  block(1, w[0], 4, 1);  // on the raw mosaic: 2x2 CFA blocks at one phase
  block(w[0], w[1], 3, 1);
  block(w[1], w[2], 3, 1);
  block(w[2], w[3], 3, 1);
  body = register_module("body", b);
  const int C = spec_.classes();
  head = register_module("head", nn::Conv2d(nn::Conv2dOptions(w[3], C, 3).padding(1)));
  regress = register_module("regress", nn::Conv2d(nn::Conv2dOptions(C, 1, 1)));
  {
    torch::NoGradGuard ng;  // start as the expected Psi under the class probabilities; refitted later
    for (int c = 0; c < C; ++c) regress->weight[0][c][0][0] = spec_.class_psi[std::size_t(c)];
    regress->bias.zero_();
  }
}

torch::Tensor upsample16(const torch::Tensor& t, std::int64_t H, std::int64_t W) {
  // Score cell n is centred on input pixel 16 n + 0.5 (each stride-2 block centres output k on input
  // 2k, the raw block on 2k + 0.5). Bilinear x16 (align_corners false) puts it at 16 n + 7.5, so the
  // map is padded by one cell and the result read from offset 23: cell n lands on 16 n + 0.5.
  namespace F = torch::nn::functional;
  const torch::Tensor p = F::pad(t, F::PadFuncOptions({1, 1, 1, 1}).mode(torch::kReplicate));
  const torch::Tensor u = F::interpolate(p, F::InterpolateFuncOptions()
                                                .size(std::vector<std::int64_t>{p.size(2) * kStride, p.size(3) * kStride})
                                                .mode(torch::kBilinear)
                                                .align_corners(false));
  return u.slice(2, 23, 23 + H).slice(3, 23, 23 + W);
}

namespace {
// The window [i - r, i + r] clipped to [0, n) of each index i: its ends [lo, hi) and 1 / its length.
struct BoxWindows {
  std::vector<std::int64_t> lo, hi;
  std::vector<float> inv;
  BoxWindows(std::int64_t n, std::int64_t r) : lo(static_cast<std::size_t>(n)), hi(static_cast<std::size_t>(n)), inv(static_cast<std::size_t>(n)) {
    for (std::size_t i = 0; i < std::size_t(n); ++i) {
      lo[i] = std::max<std::int64_t>(0, std::int64_t(i) - r);
      hi[i] = std::min<std::int64_t>(n, std::int64_t(i) + r + 1);
      inv[i] = 1.0f / float(hi[i] - lo[i]);
    }
  }
};

// Mean over the window [i - r, i + r] clipped to the image, along one dimension, by a running sum
// (O(1) per pixel; a pooling kernel is O(r) and dominated full-HD inference).
torch::Tensor box_mean_1d(const torch::Tensor& x, std::int64_t dim, std::int64_t r) {
  const std::int64_t n = x.size(dim);
  const BoxWindows bw(n, r);
  const auto &lo = bw.lo, &hi = bw.hi;
  const auto& inv = bw.inv;
  std::vector<std::int64_t> shape(std::size_t(x.dim()), 1);
  shape[std::size_t(dim)] = n;
  // Running sum in double: 1920 terms of 8-bit data stay exact enough for a mean, and cheap.
  const torch::Tensor xs = x.to(torch::kFloat64);
  std::vector<std::int64_t> pad_shape(xs.sizes().begin(), xs.sizes().end());
  pad_shape[std::size_t(dim)] = 1;
  const torch::Tensor cs = torch::cat({torch::zeros(pad_shape, xs.options()), xs.cumsum(dim)}, dim);
  const torch::Tensor sum = cs.index_select(dim, torch::tensor(hi)) - cs.index_select(dim, torch::tensor(lo));
  return (sum.to(torch::kFloat32) * torch::tensor(inv).reshape(shape));
}

// The same arithmetic as box_mean_1d along W then H and the division, written out for inference
// (no autograd): one pass per direction instead of a dozen tensor operations (full HD 97 -> 4.3 ms).
// Same order of additions (double prefix sums from zero), same roundings, so the same bytes.
torch::Tensor exposure_normalised_inference(const torch::Tensor& raw, std::int64_t r) {
  const torch::Tensor x = raw.contiguous();
  const std::int64_t B = x.size(0) * x.size(1), H = x.size(2), W = x.size(3);
  torch::Tensor out = torch::empty_like(x);
  const float* src = x.data_ptr<float>();
  float* dst = out.data_ptr<float>();
  const BoxWindows bx(W, r), by(H, r);
  const auto &lx = bx.lo, &hx = bx.hi, &ly = by.lo, &hy = by.hi;
  const auto &ix = bx.inv, &iy = by.inv;
  std::vector<float> across(std::size_t(H * W));     // the row means
  std::vector<double> prefix(std::size_t((H + 1) * W));  // column prefix sums of the row means
  for (std::int64_t b = 0; b < B; ++b) {
    const float* img = src + b * H * W;
    at::parallel_for(0, H, 16, [&](std::int64_t y0, std::int64_t y1) {
      std::vector<double> cs(std::size_t(W + 1));
      for (std::int64_t y = y0; y < y1; ++y) {
        const float* row = img + y * W;
        cs[0] = 0;
        for (std::int64_t i = 0; i < W; ++i) cs[std::size_t(i + 1)] = cs[std::size_t(i)] + double(row[i]);
        float* a = across.data() + y * W;
        for (std::int64_t i = 0; i < W; ++i)
          a[i] = float(cs[std::size_t(hx[std::size_t(i)])] - cs[std::size_t(lx[std::size_t(i)])]) * ix[std::size_t(i)];
      }
    });
    at::parallel_for(0, W, 64, [&](std::int64_t x0, std::int64_t x1) {
      for (std::int64_t i = x0; i < x1; ++i) prefix[std::size_t(i)] = 0;
      for (std::int64_t y = 0; y < H; ++y) {
        const float* a = across.data() + y * W;
        const double* p = prefix.data() + y * W;
        double* q = prefix.data() + (y + 1) * W;
        for (std::int64_t i = x0; i < x1; ++i) q[i] = p[i] + double(a[i]);
      }
    });
    float* o = dst + b * H * W;
    at::parallel_for(0, H, 16, [&](std::int64_t y0, std::int64_t y1) {
      for (std::int64_t y = y0; y < y1; ++y) {
        const double* ph = prefix.data() + hy[std::size_t(y)] * W;
        const double* pl = prefix.data() + ly[std::size_t(y)] * W;
        const float inv = iy[std::size_t(y)];
        const float* row = img + y * W;
        for (std::int64_t i = 0; i < W; ++i) {
          const float mean = float(ph[i] - pl[i]) * inv;
          o[y * W + i] = row[i] / (mean + 0.02f) - 1.0f;
        }
      }
    });
  }
  return out;
}
}  // namespace

torch::Tensor exposure_normalised(const torch::Tensor& raw) {
  constexpr std::int64_t r = 15;
  const bool inference = !torch::GradMode::is_enabled() || !raw.requires_grad();
  if (inference && raw.scalar_type() == torch::kFloat32 && raw.device().is_cpu() && raw.dim() == 4 && raw.numel() > 0)
    return exposure_normalised_inference(raw, r);
  const torch::Tensor mean = box_mean_1d(box_mean_1d(raw, 3, r), 2, r);
  return raw / (mean + 0.02) - 1;
}

torch::Tensor DepthNetImpl::scores(const torch::Tensor& raw) {
  return head(body->forward(exposure_normalised(raw)));
}

torch::Tensor DepthNetImpl::inference_scores(const torch::Tensor& raw) {
  // Batch norm in eval mode is an affine map per channel, y = g (x - mu) / sqrt(var + eps) + b, so
  // it folds into the convolution before it: weights scaled by s = g / sqrt(var + eps), bias
  // b - s mu. One pass over each feature map instead of three (convolution, normalisation, ReLU
  // in place). Folded per call (a few kilobytes of weights): never stale after training steps.
  namespace F = torch::nn::functional;
  torch::Tensor x = exposure_normalised(raw);
  const auto& mods = body->children();
  for (std::size_t i = 0; i + 2 < mods.size(); i += 3) {
    const auto* conv = mods[i]->as<nn::Conv2d>();
    const auto* bn = mods[i + 1]->as<nn::BatchNorm2d>();
    if (!conv || !bn) throw std::logic_error("DepthNet body: expected CONV-BN-ReLU blocks");
    const auto& bo = bn->options;
    const torch::Tensor s = bn->weight / torch::sqrt(bn->running_var + bo.eps());
    const torch::Tensor w = conv->weight * s.reshape({-1, 1, 1, 1});
    const torch::Tensor b = bn->bias - s * bn->running_mean;
    const auto& co = conv->options;
    x = F::conv2d(x, w, F::Conv2dFuncOptions().bias(b).stride(co.stride()).padding(c10::get<torch::ExpandingArray<2>>(co.padding()))).relu_();
  }
  return head(x);
}

torch::Tensor DepthNetImpl::patch_logits(const torch::Tensor& raw) { return scores(raw).mean({2, 3}); }
torch::Tensor DepthNetImpl::low_probs(const torch::Tensor& raw) { return torch::softmax(scores(raw), 1); }
torch::Tensor DepthNetImpl::dense_probs(const torch::Tensor& raw) { return upsample16(low_probs(raw), raw.size(2), raw.size(3)); }
torch::Tensor DepthNetImpl::dense_psi(const torch::Tensor& raw) {
  // The 1x1 regression on the class probabilities commutes with the (shared, linear) upsampling, so
  // it runs at stride 16 and only one channel is interpolated.
  return upsample16(regress(low_probs(raw)), raw.size(2), raw.size(3));
}

std::vector<torch::Tensor> DepthNetImpl::pretrained_parameters() {
  std::vector<torch::Tensor> p = body->parameters();
  for (auto& t : head->parameters()) p.push_back(t);
  return p;
}

fs::path default_model_dir() { return models_dir() / "fcn" / kDefaultModel; }

std::string unsuitable_camera(const DepthModel& m, const simulate::CameraConfig& camera) {
  auto optics = [](const simulate::CameraConfig& c) {
    json j = c.to_json();
    j.erase("name");
    j.erase("psf");
    for (const char* k : {"noise", "width_px", "height_px"}) j["sensor"].erase(k);
    return j;
  };
  const json a = optics(m.camera), b = optics(camera);
  if (a == b) return {};
  std::string fields;
  for (const auto& op : json::diff(a, b)) {
    std::string path = op.value("path", std::string());
    if (!path.empty() && path[0] == '/') path = path.substr(1);
    for (char& ch : path)
      if (ch == '/') ch = '.';
    if (fields.find(path) == std::string::npos) fields += (fields.empty() ? "" : ", ") + path;
  }
  return "the model was trained for another camera (" + camera.name + " differs in " + fields + ")";
}

void save_model(const DepthModel& m, const fs::path& dir) {
  fs::create_directories(dir);
  const fs::path pt = dir / "model.pt", tmp = dir / "model.pt.tmp";
  torch::serialize::OutputArchive ar;
  m.net->save(ar);
  ar.save_to(tmp.string());
  fs::rename(tmp, pt);
  json j = {{"format", "phasebench-fcn-1"},
            {"network", m.net->spec().to_json()},
            {"camera", m.camera.to_json()},
            {"continuous", m.continuous},
            {"weights_sha256", sha256_file(pt)},
            {"provenance", m.provenance}};
  if (!m.class_prior.empty()) j["class_prior"] = m.class_prior;
  write_text_atomic(dir / "model.json", j.dump(1) + "\n");
}

namespace {
// The one rule for a class prior, whether written or read: one finite share >= 0 per class, sum 1.
void check_class_prior(const std::vector<double>& prior, int classes, const std::string& where) {
  if (int(prior.size()) != classes)
    throw UsageError(where + ": class_prior has " + std::to_string(prior.size()) + " shares for " + std::to_string(classes) + " classes");
  double sum = 0;
  for (double p : prior) {
    if (!std::isfinite(p) || p < 0) throw UsageError(where + ": class_prior shares must be finite and >= 0");
    sum += p;
  }
  if (std::abs(sum - 1) > 1e-6) throw UsageError(where + ": class_prior shares sum to " + std::to_string(sum) + ", not 1");
}
}  // namespace

void record_class_prior(const fs::path& dir, const std::vector<double>& prior, const json& source) {
  const fs::path mj = dir / "model.json";
  json j = load_json_file(mj.string());
  check_class_prior(prior, NetSpec::from_json(j.at("network")).classes(), mj.string());
  j["class_prior"] = prior;
  j["class_prior_source"] = source;
  write_text_atomic(mj, j.dump(1) + "\n");
}

// LibTorch's first op sets OpenMP's thread count of the calling thread to its own default (1 on this
// 2-core VM), which every later OpenMP region of the process then inherits: after an FCN call the
// harness ran each following method on one core. Pinning LibTorch to phasebench's thread count
// first keeps both at --threads (LibTorch's OpenMP build reads and sets OpenMP's own count).
void pin_torch_threads(int threads) {
  const int n = threads > 0 ? threads : thread_count();
  if (torch::get_num_threads() != n) torch::set_num_threads(n);
}

DepthModel load_model(const fs::path& dir) {
  pin_torch_threads(0);
  const fs::path mj = dir / "model.json", pt = dir / "model.pt";
  if (!fs::exists(mj) || !fs::exists(pt))
    throw UsageError("FCN model " + dir.string() + ": needs model.json and model.pt (train one with `phasebench train fcn`)");
  const json j = load_json_file(mj.string());
  if (j.value("format", std::string()) != "phasebench-fcn-1") throw UsageError(mj.string() + ": not a phasebench FCN model");
  if (sha256_file(pt) != j.at("weights_sha256").get<std::string>())
    throw UsageError(pt.string() + ": SHA-256 differs from model.json (a corrupt or replaced weights file)");
  DepthModel m;
  m.net = DepthNet(NetSpec::from_json(j.at("network")));
  torch::serialize::InputArchive ar;
  ar.load_from(pt.string());
  m.net->load(ar);
  m.net->eval();
  m.camera = simulate::CameraConfig::from_json(j.at("camera"));
  m.continuous = j.value("continuous", false);
  m.provenance = j.value("provenance", json::object());
  if (j.contains("class_prior")) {
    if (!j.at("class_prior").is_array()) throw UsageError(mj.string() + ": class_prior must be an array of shares");
    for (const auto& v : j.at("class_prior"))
      if (!v.is_number()) throw UsageError(mj.string() + ": class_prior must be an array of shares");
    m.class_prior = j.at("class_prior").get<std::vector<double>>();
    check_class_prior(m.class_prior, m.net->spec().classes(), mj.string());
  }
  return m;
}

torch::Tensor raw_tensor(const Image& raw) {
  if (raw.channels != 1) throw UsageError("FCN depth: the raw must be one channel (a Bayer mosaic)");
  if (raw.width < 1 || raw.height < 1) throw UsageError("FCN depth: empty raw image");
  torch::Tensor t = torch::from_blob(const_cast<float*>(raw.data.data()), {1, 1, raw.height, raw.width}, torch::kFloat32).clone();
  t = torch::nan_to_num(t, 0.0, 1.0, 0.0).clamp(0, 1);
  const int H = (raw.height + kStride - 1) / kStride * kStride, W = (raw.width + kStride - 1) / kStride * kStride;
  // Reflection (without repeating the edge) maps row H-1+d to H-1-d: same parity, same CFA colour.
  // It needs the image longer than the pad, so tiny frames grow by repeated reflection.
  while (t.size(2) < H || t.size(3) < W) {
    const std::int64_t ph = std::min<std::int64_t>(H - t.size(2), t.size(2) - 1), pw = std::min<std::int64_t>(W - t.size(3), t.size(3) - 1);
    if (ph <= 0 && pw <= 0) {  // a 1-pixel dimension: repeat it (a 1-px frame has one colour only anyway)
      t = torch::nn::functional::pad(t, torch::nn::functional::PadFuncOptions({0, W - t.size(3), 0, H - t.size(2)}).mode(torch::kReplicate));
      break;
    }
    t = torch::nn::functional::pad(t, torch::nn::functional::PadFuncOptions({0, std::max<std::int64_t>(pw, 0), 0, std::max<std::int64_t>(ph, 0)}).mode(torch::kReflect));
  }
  return t;
}

namespace {
// upsample16 (replicate pad by one cell, bilinear x16 with align_corners false, read from offset
// 23) written out for inference, separably: each source row of each map is first interpolated
// along x (C x (h + 2) x W floats), then an output row blends two of those rows.
struct Upsampler {
  std::int64_t C = 0, h = 0, w = 0, H = 0, W = 0;
  std::vector<std::int64_t> y0, y1;  // padded source rows of each output row
  std::vector<float> ly;             // the weight of y1
  std::vector<float> across;         // [C][h + 2][W]

  Upsampler(const torch::Tensor& low, std::int64_t H_, std::int64_t W_) : H(H_), W(W_) {
    const torch::Tensor p = low.to(torch::kFloat32).contiguous();
    if (p.dim() != 4 || p.size(0) != 1) throw std::invalid_argument("FCN upsampling: expects a [1, C, h, w] map");
    C = p.size(1), h = p.size(2), w = p.size(3);
    const std::int64_t hp = h + 2, wp = w + 2;
    std::vector<std::int64_t> x0, x1;
    std::vector<float> lx;
    taps(H, hp, y0, y1, ly);
    taps(W, wp, x0, x1, lx);
    const float* pp = p.data_ptr<float>();
    across.resize(static_cast<std::size_t>(C * hp * W));
    at::parallel_for(0, C * hp, 1, [&](std::int64_t b, std::int64_t e) {
      for (std::int64_t k = b; k < e; ++k) {
        const float* row = pp + ((k / hp) * h + source(k % hp, h)) * w;
        float* o = across.data() + k * W;
        for (std::int64_t x = 0; x < W; ++x) {
          const float l = lx[std::size_t(x)];
          o[x] = (1.0f - l) * row[source(x0[std::size_t(x)], w)] + l * row[source(x1[std::size_t(x)], w)];
        }
      }
    });
  }
  const float* row(std::int64_t c, std::int64_t padded_row) const { return across.data() + (c * (h + 2) + padded_row) * W; }

  // Output index o reads padded cells i0 and i1 = min(i0 + 1, n - 1) with weight l on i1, at the
  // source position torch computes: (o + 23 + 0.5) / 16 - 0.5, clamped at 0.
  static void taps(std::int64_t n_out, std::int64_t n_pad, std::vector<std::int64_t>& i0, std::vector<std::int64_t>& i1, std::vector<float>& l1) {
    i0.resize(std::size_t(n_out)), i1.resize(std::size_t(n_out)), l1.resize(std::size_t(n_out));
    const float scale = float(n_pad) / float(n_pad * kStride);
    for (std::int64_t o = 0; o < n_out; ++o) {
      const float src = std::max(0.0f, scale * (float(o + 23) + 0.5f) - 0.5f);
      const std::int64_t a = std::min<std::int64_t>(std::int64_t(src), n_pad - 1);
      i0[std::size_t(o)] = a;
      i1[std::size_t(o)] = std::min<std::int64_t>(a + 1, n_pad - 1);
      l1[std::size_t(o)] = src - float(a);
    }
  }
  // Padded cell j is source cell clamp(j - 1, 0, n - 1) (replicate padding).
  static std::int64_t source(std::int64_t j, std::int64_t n) { return std::clamp<std::int64_t>(j - 1, 0, n - 1); }
};

// best/cls over one output row: v = h0 a + h1 b for class c (a, b: the class's two source rows,
// already interpolated along x), kept where it beats the best so far (the first class wins ties).
__attribute__((target_clones("avx2", "default"))) void row_arg_max(const float* a, const float* b, float h0, float h1, std::int64_t c,
                                                                  float* best, std::int64_t* cls, std::int64_t n) {
  for (std::int64_t i = 0; i < n; ++i) {
    const float v = h0 * a[i] + h1 * b[i];
    const bool win = v > best[i];
    best[i] = win ? v : best[i];
    cls[i] = win ? c : cls[i];
  }
}
}  // namespace

torch::Tensor upsample16_inference(const torch::Tensor& low, std::int64_t H, std::int64_t W) {
  const Upsampler u(low, H, W);
  torch::Tensor out = torch::empty({u.C, H, W}, torch::kFloat32);
  float* op = out.data_ptr<float>();
  at::parallel_for(0, u.C * H, 8, [&](std::int64_t b, std::int64_t e) {
    for (std::int64_t k = b; k < e; ++k) {
      const std::int64_t c = k / H, y = k % H;
      const float l = u.ly[std::size_t(y)];
      const float *a = u.row(c, u.y0[std::size_t(y)]), *bb = u.row(c, u.y1[std::size_t(y)]);
      float* o = op + k * W;
      for (std::int64_t x = 0; x < W; ++x) o[x] = (1.0f - l) * a[x] + l * bb[x];
    }
  });
  return out;
}

std::pair<torch::Tensor, torch::Tensor> upsampled_arg_max(const torch::Tensor& low, std::int64_t H, std::int64_t W) {
  const Upsampler u(low, H, W);
  torch::Tensor cls = torch::empty({H, W}, torch::kInt64), best = torch::empty({H, W}, torch::kFloat32);
  std::int64_t* cp = cls.data_ptr<std::int64_t>();
  float* bp = best.data_ptr<float>();
  at::parallel_for(0, H, 8, [&](std::int64_t b, std::int64_t e) {
    for (std::int64_t y = b; y < e; ++y) {
      float* bo = bp + y * W;
      std::int64_t* co = cp + y * W;
      std::fill(bo, bo + W, -std::numeric_limits<float>::infinity());
      std::fill(co, co + W, std::int64_t(0));
      const float l = u.ly[std::size_t(y)];
      for (std::int64_t c = 0; c < u.C; ++c) row_arg_max(u.row(c, u.y0[std::size_t(y)]), u.row(c, u.y1[std::size_t(y)]), 1.0f - l, l, c, bo, co, W);
    }
  });
  return {cls, best};
}

DepthEstimate estimate_depth(DepthModel& m, const Image& raw, Output out, int threads, int shifts) {
  const auto t0 = std::chrono::steady_clock::now();
  if (out == Output::Continuous && !m.continuous)
    throw UsageError("FCN depth: this model's regression head is not trained; use the discrete output (fcn-discrete)");
  pin_torch_threads(threads);
  c10::InferenceMode inference;  // no autograd records, no version counters
  m.net->eval();
  const torch::Tensor x = raw_tensor(raw);
  if (shifts != 1 && shifts != 2) throw UsageError("FCN depth: shifts must be 1 or 2");
  torch::Tensor log_prior;
  if (m.flat_prior) {
    if (int(m.class_prior.size()) != m.net->spec().classes())
      throw UsageError("FCN depth: a flat Psi prior needs the model's class_prior (none recorded in its model.json; `phasebench fcn prior`)");
    log_prior = torch::tensor(m.class_prior, torch::kFloat64).clamp_min(1e-6).log().to(torch::kFloat32).view({1, -1, 1, 1});
  }
  const auto probs_of = [&](const torch::Tensor& in) {
    const torch::Tensor s = m.net->inference_scores(in);
    return torch::softmax(log_prior.defined() ? s - log_prior : s, 1);
  };
  const torch::Tensor low = probs_of(x);  // [1, C, H/16, W/16]
  const std::int64_t H = x.size(2), W = x.size(3);
  torch::Tensor psi, conf;
  if (shifts == 2 && H >= 32 && W >= 32) {
    // Each pass sees the frame moved right / down by (sx, sy), padded to a multiple of 16 by
    // reflection; its upsampled probabilities are moved back and averaged.
    namespace F = torch::nn::functional;
    torch::Tensor sum;
    for (std::int64_t sy : {0, 8})
      for (std::int64_t sx : {0, 8}) {
        const torch::Tensor lo = (sx || sy) ? probs_of(F::pad(x, F::PadFuncOptions({sx, sx ? kStride - sx : 0, sy, sy ? kStride - sy : 0})
                                                                  .mode(torch::kReflect)))
                                            : low;
        const torch::Tensor p = upsample16_inference(lo, H + (sy ? kStride : 0), W + (sx ? kStride : 0)).slice(1, sy, sy + H).slice(2, sx, sx + W);
        sum = sum.defined() ? sum + p : p.clone();
      }
    const torch::Tensor probs = sum / 4;  // [C, H, W]
    if (out == Output::Continuous) {
      psi = m.net->regress(probs.unsqueeze(0))[0][0];
    } else {
      const auto& cp = m.net->spec().class_psi;
      psi = torch::tensor(cp, torch::kFloat64).to(torch::kFloat32).index({probs.argmax(0)});
    }
    conf = std::get<0>(probs.max(0));
  } else if (out == Output::Continuous) {
    // Psi and the confidence (the winning class's probability) at stride 16, then interpolated.
    psi = upsample16_inference(m.net->regress(low), H, W)[0];
    conf = upsample16_inference(std::get<0>(low.max(1, true)), H, W)[0];
  } else {
    // The arg max of the interpolated probabilities, without materialising the 15 full-size maps.
    const auto [cls, c] = upsampled_arg_max(low, H, W);
    const auto& cp = m.net->spec().class_psi;
    psi = torch::tensor(cp, torch::kFloat64).to(torch::kFloat32).index({cls});
    conf = c;
  }
  // Bounded output whatever the input: the regression may not leave the trained range by much.
  const auto& cp = m.net->spec().class_psi;
  psi = psi.clamp(cp.front() - 0.5, cp.back() + 0.5);
  DepthEstimate e;
  e.psi = Image(raw.width, raw.height, {"Psi"});
  e.confidence = Image(raw.width, raw.height, {"confidence"});
  const torch::Tensor ps = psi.slice(0, 0, raw.height).slice(1, 0, raw.width).contiguous();
  const torch::Tensor cs = conf.slice(0, 0, raw.height).slice(1, 0, raw.width).contiguous();
  std::copy(ps.data_ptr<float>(), ps.data_ptr<float>() + ps.numel(), e.psi.data.begin());
  std::copy(cs.data_ptr<float>(), cs.data_ptr<float>() + cs.numel(), e.confidence.data.begin());
  e.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return e;
}

}  // namespace phasebench::fcn
