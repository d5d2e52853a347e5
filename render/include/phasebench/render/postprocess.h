#pragma once
// What happens to a Cycles render between Blender and the data set: exposure, denoising with the
// render's own guides (albedo, normal, depth), and the measures that say whether a frame is fit for
// training (texture the blur can be read from, clipped and black pixels, render noise).
#include <nlohmann/json.hpp>

#include "phasebench/core/image.h"

namespace phasebench::render {

// Scales linear RGB so that the `percentile` of max(R, G, B) lands at `target` (an 8-bit camera's
// auto-exposure: neither a dark nor a clipped frame). Returns the scale applied.
struct Exposure {
  double scale = 1, clipped_fraction = 0, black_fraction = 0;  // after scaling: any channel >= 1; all < 0.5/255
};
Exposure auto_expose(Image& rgb, double target = 0.9, double percentile = 0.995);
Exposure exposure_stats(const Image& rgb);  // the fractions only (scale 1)

// Denoises a low-sample render: the illumination rgb / albedo is smoothed by a joint bilateral
// filter guided by the surface normal and log depth (so it never blurs across an object edge or a
// crease), then multiplied back by the albedo, which carries the texture untouched.
// The defaults are the least error against a 1024-sample reference among the settings that keep
// >= 90 % of the texture power (scripts/render-denoise-sweep.py, reports/render/denoise/); the
// wider filter used before (19 px, sigma 6 px, depth weight 5) halved the noise between seeds but
// smoothed away twice as much real shading.
struct DenoiseOptions {
  int diameter_px = 11;
  double sigma_space_px = 3.0;
  double sigma_guide = 0.12;    // in units of normal components; log depth is scaled by depth_weight
  double depth_weight = 20.0;   // a 2 % depth step counts as 0.4 in the guide (3.3 sigma): an object edge
  double albedo_floor = 0.02;   // below it the illumination estimate is too noisy to divide by
  // With light passes (denoise_light_paths): the indirect and glossy light take the filter above;
  // the direct diffuse light (shadows, bump shading, and most of the noise) its own, lighter one
  // (sigma 0: left as rendered).
  int direct_diameter_px = 7;
  double direct_sigma_space_px = 2.0;
  double direct_sigma_guide = 0.12;
  bool light_paths = true;      // use the light passes where the render has them
};
Image denoise_with_guides(const Image& rgb, const Image& albedo, const Image& normal, const Image& depth,
                          const DenoiseOptions& opt = {});

// Cycles' colour render split by light path (the DiffDir/DiffInd/DiffCol, GlossDir/GlossInd/GlossCol
// passes): combined = DiffCol (DiffDir + DiffInd) + GlossCol (GlossDir + GlossInd) + the rest.
struct LightPasses {
  Image diffuse_direct, diffuse_indirect, diffuse_color, glossy_direct, glossy_indirect, glossy_color;
};
// Denoises by light path: the indirect diffuse and the glossy light are smoothed as above, the
// direct diffuse light (where shadows and bump shading live) by its own, lighter filter or not at
// all; each is multiplied by its colour pass, and what the passes do not hold is added back unchanged.
Image denoise_light_paths(const Image& rgb, const LightPasses& passes, const Image& normal, const Image& depth,
                          const DenoiseOptions& opt = {});

// Share of foreground pixels (depth < 1e9) whose albedo luma has a standard deviation below
// `threshold` over a window x window neighbourhood: surfaces a blur cannot be read from.
double textureless_fraction(const Image& albedo, const Image& depth, int window = 15, double threshold = 0.004);

// The lag (px) at which the normalised autocorrelation of a single-channel image along x first
// falls below 0.5: the size of its texture features (searched up to max_lag_px; returns max_lag_px
// when it never falls that far).
double correlation_length_px(const Image& gray, int max_lag_px = 64);

// Two renders of one spec with different Cycles seeds (and optionally a many-sample reference):
// per-render noise sigma = std(a - b) / sqrt(2) in DN of the 8-bit scale, over all pixels, on
// object edges (depth steps) and on textured areas; bias of a against the reference; and the ratio
// of a's texture power to the reference's in high-frequency bands (1 = texture kept by denoising).
nlohmann::json compare_renders(const Image& a, const Image& b, const Image& depth, const Image* reference = nullptr,
                               const Image* albedo = nullptr);

}  // namespace phasebench::render
