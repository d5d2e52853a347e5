#pragma once
// Depth -> Psi for a whole image, quantised to the camera's Psi grid (thesis Sec. 5.4.3:
// "quasi-continuous" imaging at step 0.1). Each pixel gets the index of its Psi bin.
//
// Policies: depth >= background_depth_m (Blender writes 1e10 for background) or +inf is sky and
// maps to the far Psi; finite depths beyond the range are clamped and counted; NaN, zero or
// negative depth (and NaN Psi) are errors unless the invalid policy says otherwise.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "phasebench/core/image.h"
#include "phasebench/simulate/optics.h"

namespace phasebench::simulate {

enum class InvalidDepthPolicy {
  Error,  // throw UsageError naming the first bad pixel
  Far,    // treat as background (far Psi), counted as invalid, still marked valid
  Mask,   // image it as background but mark it invalid (excluded from depth metrics)
};
InvalidDepthPolicy parse_invalid_policy(const std::string& s);  // "error", "far", "mask"
std::string to_string(InvalidDepthPolicy p);

struct PsiMap {
  int width = 0, height = 0;
  std::vector<int> bin;                 // per pixel, index k of psi_at(k)
  std::vector<std::uint8_t> valid;      // 1 where the ground truth is usable
  std::vector<float> psi_continuous;    // Psi before quantisation, clamped to the range (background: psi_infinity)
  std::size_t clamped_near = 0;         // finite Psi above psi_max
  std::size_t clamped_far = 0;          // finite Psi below psi_min (background excluded)
  std::size_t background = 0;           // sky / infinite depth
  std::size_t invalid = 0;              // NaN, zero or negative
  std::vector<std::size_t> histogram;   // pixels per bin (psi_count() entries)

  std::vector<int> occupied_bins() const;  // ascending
  double clamped_fraction() const;
};

struct PsiMapOptions {
  InvalidDepthPolicy invalid = InvalidDepthPolicy::Error;
  double background_depth_m = 1e9;  // depths at or beyond this are background
};

PsiMap psi_map_from_depth(const Optics& optics, const Image& depth_m, const PsiMapOptions& opt = {});
PsiMap psi_map_from_psi(const CameraConfig& cfg, const Image& psi, const PsiMapOptions& opt = {});
PsiMap constant_psi_map(const CameraConfig& cfg, int width, int height, double psi);

// The quantised Psi of each pixel (channel "Psi"), and the depth in metres of the continuous Psi
// (channel "Z"; +inf for background).
Image psi_image(const CameraConfig& cfg, const PsiMap& m);
Image depth_image(const Optics& optics, const PsiMap& m);
// Depth in metres (channel "Z", Eq. 68) of every pixel of a Psi image (an estimate, say): +inf at and
// beyond Psi_infinity, NaN where the Psi is NaN.
Image depth_from_psi_image(const Optics& optics, const Image& psi);

}  // namespace phasebench::simulate
