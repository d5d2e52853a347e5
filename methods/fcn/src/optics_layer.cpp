#include "phasebench/methods/fcn/optics_layer.h"

#include <algorithm>
#include <cmath>

#include "phasebench/core/error.h"
#include "phasebench/core/json_fields.h"
#include "phasebench/simulate/optics.h"
#include "phasebench/simulate/sensor.h"

namespace phasebench::fcn {
namespace {
const auto kF64 = torch::TensorOptions().dtype(torch::kFloat64);

torch::Tensor from_vector(const std::vector<double>& v) {
  return torch::from_blob(const_cast<double*>(v.data()), {std::int64_t(v.size())}, kF64).clone();
}
// Eigen stores column-major, so an R x C matrix's buffer read row-major is its C x R transpose.
torch::Tensor transposed(const Eigen::MatrixXd& m) {
  return torch::from_blob(const_cast<double*>(m.data()), {std::int64_t(m.cols()), std::int64_t(m.rows())}, kF64).clone();
}
bool is_fixed_edge(double r) { return r <= 1e-12 || r >= 1 - 1e-12; }
}  // namespace

OpticsLayerImpl::OpticsLayerImpl(const simulate::CameraConfig& camera, OpticsLayerOptions opt)
    : camera_(camera), opt_(opt) {
  if (opt_.kernel_px < 3 || opt_.kernel_px % 2 == 0) throw ConfigError("optics.kernel_px: must be odd and >= 3");
  if (!(opt_.edge_width >= 0)) throw ConfigError("optics.edge_width: must be >= 0");
  const auto& m = camera_.mask;
  if (!m.empty() && m.radii.size() != m.phases_rad.size() + 1)
    throw ConfigError("mask: the learned mask needs contiguous rings (radii = phases + 1 edges)");
  const simulate::Optics optics(camera_);
  if (!optics.radially_symmetric()) throw ConfigError("zernike: the optics layer needs a radially symmetric pupil");
  std::vector<double> free;
  for (double r : m.radii) free.push_back(opt_.edge_width > 0 && opt_.learn_radii && !is_fixed_edge(r) ? 1.0 : 0.0);
  radii = register_parameter("radii", from_vector(m.radii), opt_.edge_width > 0 && opt_.learn_radii && !m.empty());
  phases = register_parameter("phases", from_vector(m.phases_rad), opt_.learn_phases && !m.empty());
  free_edge_ = register_buffer("free_edge", from_vector(free).to(torch::kBool));
  simulate::RadialQuadrature panel;
  if (opt_.edge_width > 0) panel = simulate::panel_quadrature(opt_.panels, opt_.nodes_per_panel);
  for (int c = 0; c < optics.channel_count(); ++c) {
    const simulate::PsfOperator op = optics.psf_operator(c, opt_.kernel_px, opt_.edge_width > 0 ? &panel : nullptr);
    if (c == 0) {
      std::vector<std::int64_t> idx(op.octant_of_pixel.begin(), op.octant_of_pixel.end());
      octant_index_ = register_buffer("octant_index", torch::tensor(idx, torch::kInt64));
    }
    std::vector<Sample> ss;
    for (const auto& s : op.samples) {
      Sample t{s.weight, s.psi_scale, s.mask_scale, s.norm, from_vector(s.rho), {}, from_vector(s.zernike_ref),
               transposed(s.hankel), transposed(s.pixel)};
      t.rho2 = t.rho * t.rho;
      ss.push_back(std::move(t));
    }
    channels_.push_back(std::move(ss));
  }
}

torch::Tensor OpticsLayerImpl::mask_profile(const torch::Tensor& rho) const {
  torch::Tensor out = torch::zeros_like(rho);
  if (phases.numel() == 0) return out;
  const auto n_edges = radii.size(0);
  std::vector<torch::Tensor> step;
  for (std::int64_t e = 0; e < n_edges; ++e) {
    const torch::Tensor r = radii[e];
    const bool soft = opt_.edge_width > 0 && free_edge_[e].item<bool>();
    // Step up at the edge: a logistic of the stated width, or the exact indicator rho >= r.
    step.push_back(soft ? torch::sigmoid((rho - r) / opt_.edge_width) : (rho >= r).to(torch::kFloat64));
  }
  for (std::int64_t k = 0; k + 1 < n_edges; ++k) out = out + phases[k] * (step[k] - step[k + 1]);
  return out;
}

torch::Tensor OpticsLayerImpl::forward(const torch::Tensor& psi_in, bool normalise) {
  const torch::Tensor psi = psi_in.to(torch::kFloat64).reshape({-1, 1});
  std::vector<torch::Tensor> per_channel;
  const auto k = opt_.kernel_px;
  for (const auto& samples : channels_) {
    torch::Tensor kern;
    for (const auto& s : samples) {
      const torch::Tensor mask = mask_profile(s.rho).unsqueeze(0);
      const torch::Tensor phase = s.psi_scale * (psi * s.rho2.unsqueeze(0) + s.zernike.unsqueeze(0)) + s.mask_scale * mask;
      const torch::Tensor fr = torch::cos(phase).matmul(s.hankel_t), fi = torch::sin(phase).matmul(s.hankel_t);
      const torch::Tensor octant = ((fr * fr + fi * fi) * s.norm).matmul(s.pixel_t);  // [n, n_oct]
      const torch::Tensor full = s.weight * octant.index_select(1, octant_index_);
      kern = kern.defined() ? kern + full : full;
    }
    per_channel.push_back(kern.reshape({-1, 1, k, k}));
  }
  torch::Tensor out = torch::cat(per_channel, 1);
  if (normalise) out = out / out.sum({2, 3}, true);
  return out;
}

void OpticsLayerImpl::project() {
  torch::NoGradGuard ng;
  if (radii.numel() == 0) return;
  auto r = radii.accessor<double, 1>();
  auto fr = free_edge_.accessor<bool, 1>();
  const double gap = std::max(opt_.edge_width, 1e-3);  // rings keep at least one edge width
  for (std::int64_t e = 0; e < radii.size(0); ++e) {
    if (!fr[e]) continue;
    double lo = e > 0 ? r[e - 1] + gap : gap, hi = e + 1 < radii.size(0) ? r[e + 1] - gap : 1 - gap;
    if (lo > hi) lo = hi = 0.5 * (lo + hi);
    r[e] = std::clamp(r[e], lo, hi);
  }
}

simulate::RingMask OpticsLayerImpl::mask() const {
  simulate::RingMask m = camera_.mask;
  auto r = radii.contiguous();
  auto p = phases.contiguous();
  m.radii.assign(r.data_ptr<double>(), r.data_ptr<double>() + r.numel());
  m.phases_rad.assign(p.data_ptr<double>(), p.data_ptr<double>() + p.numel());
  return m;
}

simulate::CameraConfig OpticsLayerImpl::camera() const {
  simulate::CameraConfig c = camera_;
  c.mask = mask();
  return c;
}

torch::Tensor image_contexts(const torch::Tensor& contexts, const torch::Tensor& kernels, int patch_px) {
  const std::int64_t S = contexts.size(-1), k = kernels.size(-1);
  if (contexts.size(-2) != S || S < patch_px + k - 1 || (S - patch_px) % 2)
    throw UsageError("image_contexts: contexts of " + std::to_string(S) + " px cannot give a valid " + std::to_string(patch_px) +
                     " px patch with a " + std::to_string(k) + " px kernel");
  const torch::Tensor kp = torch::constant_pad_nd(kernels.to(contexts.dtype()), {0, S - k, 0, S - k});
  const torch::Tensor y = torch::fft::irfft2(torch::fft::rfft2(contexts) * torch::fft::rfft2(kp), torch::IntArrayRef{S, S});
  // Circular convolution: output n holds sum_m k[m] x[n - m]; patch pixel p sits at n = margin + p + k/2.
  const std::int64_t o = (S - patch_px) / 2 + k / 2;
  return y.slice(-2, o, o + patch_px).slice(-1, o, o + patch_px);
}

torch::Tensor bayer_mosaic(const torch::Tensor& rgb, simulate::Cfa cfa) {
  const std::int64_t H = rgb.size(-2), W = rgb.size(-1);
  torch::Tensor m = torch::zeros({1, 3, H, W}, rgb.options());
  auto a = m.accessor<float, 4>();
  for (std::int64_t y = 0; y < H; ++y)
    for (std::int64_t x = 0; x < W; ++x) a[0][simulate::cfa_colour(cfa, int(x), int(y))][y][x] = 1;
  return (rgb * m).sum(1, true);
}

torch::Tensor sensor_readout(const torch::Tensor& raw, double sigma_dn, int bit_depth, torch::Generator& gen) {
  torch::Tensor x = raw;
  if (sigma_dn > 0) x = x + (sigma_dn / 255.0) * torch::randn(raw.sizes(), gen, raw.options());
  x = x.clamp(0, 1);
  const double levels = std::ldexp(1.0, bit_depth) - 1;
  return x + ((x * levels).round() / levels - x).detach();  // straight-through rounding
}

}  // namespace phasebench::fcn
