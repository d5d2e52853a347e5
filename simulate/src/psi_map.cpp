#include "phasebench/simulate/psi_map.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "phasebench/core/error.h"
#include "phasebench/core/json_fields.h"

namespace phasebench::simulate {

InvalidDepthPolicy parse_invalid_policy(const std::string& s) {
  if (s == "error") return InvalidDepthPolicy::Error;
  if (s == "far") return InvalidDepthPolicy::Far;
  if (s == "mask") return InvalidDepthPolicy::Mask;
  throw UsageError("invalid-depth policy: expected error, far or mask, got \"" + s + "\"");
}
std::string to_string(InvalidDepthPolicy p) {
  switch (p) {
    case InvalidDepthPolicy::Error: return "error";
    case InvalidDepthPolicy::Far: return "far";
    case InvalidDepthPolicy::Mask: return "mask";
  }
  return "?";
}

std::vector<int> PsiMap::occupied_bins() const {
  std::vector<int> b;
  for (std::size_t k = 0; k < histogram.size(); ++k)
    if (histogram[k]) b.push_back(int(k));
  return b;
}
double PsiMap::clamped_fraction() const {
  const double n = double(bin.size());
  return n > 0 ? double(clamped_near + clamped_far) / n : 0.0;
}

namespace {
enum class Kind { Finite, Background, Invalid };

// Shared core: classify and quantise per-pixel Psi values.
template <class F>
PsiMap build(const CameraConfig& cfg, int w, int h, F&& classify, const PsiMapOptions& opt, const char* what, const char* rule) {
  if (w <= 0 || h <= 0) throw UsageError(std::string(what) + ": empty image");
  PsiMap m;
  m.width = w;
  m.height = h;
  const std::size_t n = std::size_t(w) * h;
  m.bin.resize(n);
  m.valid.assign(n, 1);
  m.psi_continuous.resize(n);
  const int nb = cfg.psi_count();
  m.histogram.assign(nb, 0);
  for (std::size_t i = 0; i < n; ++i) {
    double psi = 0;
    const Kind kind = classify(i, psi);
    if (kind == Kind::Invalid) {
      ++m.invalid;
      if (opt.invalid == InvalidDepthPolicy::Error)
        throw UsageError(std::string(what) + ": pixel (" + std::to_string(i % w) + ", " + std::to_string(i / w) + ") holds " +
                         (std::isnan(psi) ? std::string("nan") : format_number(psi)) + " (" + rule +
                         "); choose an invalid-depth policy (far or mask) to accept it");
      if (opt.invalid == InvalidDepthPolicy::Mask) m.valid[i] = 0;
      psi = cfg.psi_min;
    } else if (kind == Kind::Background) {
      ++m.background;
      m.psi_continuous[i] = float(psi);  // psi_infinity: its depth stays infinite
      psi = std::clamp(psi, cfg.psi_min, cfg.psi_max);
    } else if (psi > cfg.psi_max) {
      ++m.clamped_near;
      psi = cfg.psi_max;
    } else if (psi < cfg.psi_min) {
      ++m.clamped_far;
      psi = cfg.psi_min;
    }
    if (kind != Kind::Background) m.psi_continuous[i] = float(psi);
    const int k = std::clamp(int(std::lround((psi - cfg.psi_min) / cfg.psi_step)), 0, nb - 1);
    m.bin[i] = k;
    ++m.histogram[k];
  }
  return m;
}
}  // namespace

PsiMap psi_map_from_depth(const Optics& optics, const Image& depth, const PsiMapOptions& opt) {
  if (depth.channels != 1) throw UsageError("depth map: expected one channel, got " + std::to_string(depth.channels));
  const double psi_inf = optics.psi_infinity();
  return build(
      optics.config(), depth.width, depth.height,
      [&](std::size_t i, double& psi) {
        const double z = depth.data[i];
        if (std::isnan(z) || z <= 0) {
          psi = z;  // for the message
          return Kind::Invalid;
        }
        if (!std::isfinite(z) || z >= opt.background_depth_m) {
          psi = psi_inf;
          return Kind::Background;
        }
        psi = optics.psi_from_depth(z);
        return Kind::Finite;
      },
      opt, "depth map", "depth must be positive; +inf means far");
}

PsiMap psi_map_from_psi(const CameraConfig& cfg, const Image& psi_img, const PsiMapOptions& opt) {
  if (psi_img.channels != 1) throw UsageError("Psi map: expected one channel, got " + std::to_string(psi_img.channels));
  return build(
      cfg, psi_img.width, psi_img.height,
      [&](std::size_t i, double& psi) {
        psi = psi_img.data[i];
        return std::isfinite(psi) ? Kind::Finite : Kind::Invalid;
      },
      opt, "Psi map", "Psi must be finite");
}

PsiMap constant_psi_map(const CameraConfig& cfg, int width, int height, double psi) {
  if (!std::isfinite(psi)) throw UsageError("--psi: must be finite");
  return build(
      cfg, width, height,
      [&](std::size_t, double& p) {
        p = psi;
        return Kind::Finite;
      },
      {}, "constant Psi", "");
}

Image psi_image(const CameraConfig& cfg, const PsiMap& m) {
  Image img(m.width, m.height, std::vector<std::string>{"Psi"});
  for (std::size_t i = 0; i < m.bin.size(); ++i) img.data[i] = float(cfg.psi_at(m.bin[i]));
  return img;
}

Image depth_image(const Optics& optics, const PsiMap& m) {
  Image img(m.width, m.height, std::vector<std::string>{"Z"});

  // psi_continuous is float: anything within float rounding of psi_infinity is at infinity.
  const double psi_inf = optics.psi_infinity(), tol = 1e-6 * std::max(1.0, std::fabs(psi_inf));
  for (std::size_t i = 0; i < m.bin.size(); ++i) {
    const double p = m.psi_continuous[i];
    img.data[i] = p <= psi_inf + tol ? std::numeric_limits<float>::infinity() : float(optics.depth_from_psi(p));
  }
  return img;
}

Image depth_from_psi_image(const Optics& optics, const Image& psi) {
  Image z(psi.width, psi.height, {"Z"});
  for (std::size_t i = 0; i < z.data.size(); ++i) z.data[i] = static_cast<float>(optics.depth_from_psi(psi.data[i]));
  return z;
}

}  // namespace phasebench::simulate
