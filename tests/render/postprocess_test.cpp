// Render post-processing against independent truths: analytic autocorrelations, known noise,
// a synthetic render whose illumination, albedo and noise are known exactly.
#include "phasebench/render/postprocess.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace phasebench::render {
namespace {

Image constant(int w, int h, int c, float v) { return Image(w, h, c, v); }

// albedo: a checker of `cell` px between 0.3 and 0.6; illumination: a smooth ramp in x; depth: a
// step from 1 m to 2 m at x = w/2 (where the illumination also jumps, as at a shadow edge).
struct Synthetic {
  Image clean, noisy, albedo, normal, depth;
};
Synthetic synthetic(int w, int h, int cell, float sigma, unsigned seed) {
  Synthetic s{Image(w, h, 3), Image(w, h, 3), Image(w, h, 3), Image(w, h, 3), Image(w, h, 1)};
  std::mt19937 rng(seed);
  std::normal_distribution<float> n(0.0f, sigma > 0 ? sigma : 1.0f);  // a zero stddev breaks its precondition
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const bool right = x >= w / 2;
      s.depth.at(x, y) = right ? 2.0f : 1.0f;
      s.normal.at(x, y, 2) = 1.0f;
      const float illum = (right ? 0.4f : 1.0f) * (0.8f + 0.4f * float(x) / float(w));
      for (int c = 0; c < 3; ++c) {
        const float a = ((x / cell + y / cell) % 2) ? 0.6f : 0.3f;
        s.albedo.at(x, y, c) = a;
        s.clean.at(x, y, c) = a * illum;
        s.noisy.at(x, y, c) = a * illum + (sigma > 0 ? n(rng) : 0.0f);
      }
    }
  return s;
}

double rms(const Image& a, const Image& b, int x0 = 0, int x1 = -1) {
  if (x1 < 0) x1 = a.width;
  double s = 0;
  std::size_t n = 0;
  for (int c = 0; c < a.channels; ++c)
    for (int y = 0; y < a.height; ++y)
      for (int x = x0; x < x1; ++x) {
        const double d = a.at(x, y, c) - b.at(x, y, c);
        s += d * d;
        ++n;
      }
  return std::sqrt(s / double(n));
}

TEST(RenderPost, AutoExposurePutsThePercentileAtTheTarget) {
  Image rgb(100, 100, 3);
  for (std::size_t i = 0; i < rgb.plane_size(); ++i)
    for (int c = 0; c < 3; ++c) rgb.plane(c)[i] = float(i % 1000) * 1e-3f * float(c + 1) * 0.1f;  // max channel B
  const Exposure e = auto_expose(rgb, 0.9, 0.995);
  // B ranges over 0 ... 0.2997 uniformly: its 99.5th percentile is 0.2982 (k = 9949 of 10000).
  EXPECT_NEAR(e.scale, 0.9 / (0.3 * 0.994), 0.9 / 0.3 * 2e-3);
  EXPECT_LT(e.clipped_fraction, 0.01);  // nothing reaches 1 (the top value lands at 0.905)
  // After scaling B = (i % 1000) * 9e-4: below 0.5/255 for i % 1000 in {0, 1, 2}, 3 pixels in 1000.
  EXPECT_NEAR(e.black_fraction, 0.003, 1e-4);
  Image dark = constant(8, 8, 3, 0.0f);
  EXPECT_EQ(auto_expose(dark).scale, 1.0);  // a black frame is not blown up
  EXPECT_EQ(exposure_stats(dark).black_fraction, 1.0);
}

TEST(RenderPost, DenoiserRemovesNoiseAndKeepsTextureAndEdges) {
  const Synthetic s = synthetic(128, 64, 3, 0.05f, 7);
  const Image out = denoise_with_guides(s.noisy, s.albedo, s.normal, s.depth);
  const double before = rms(s.noisy, s.clean), after = rms(out, s.clean);
  EXPECT_NEAR(before, 0.05, 0.003);
  EXPECT_LT(after, before / 3) << "noise " << before << " -> " << after;
  // The checker (3-px cells) survives: the error is noise-like, not texture lost (which would give
  // an error of about half the checker's contrast times the illumination, ~0.1).
  EXPECT_LT(after, 0.02);
  // No bleeding across the depth step: the columns next to it are as good as the rest.
  EXPECT_LT(rms(out, s.clean, 62, 66), 2.0 * after + 0.005);
  // Noise-free input is (nearly) a fixed point: the illumination ramp is smooth.
  const Image same = denoise_with_guides(s.clean, s.albedo, s.normal, s.depth);
  EXPECT_LT(rms(same, s.clean), 0.004);
}

TEST(RenderPost, LightPathDenoiserSmoothsTheIndirectLightAndKeepsTheDirect) {
  // A frame built from its passes: a textured diffuse colour, direct light with a sharp shadow
  // edge (noise-free), noisy indirect light, a glossy term, and an emissive patch in no pass.
  const int w = 96, h = 48;
  LightPasses lp{Image(w, h, 3), Image(w, h, 3), Image(w, h, 3), Image(w, h, 3), Image(w, h, 3), Image(w, h, 3)};
  Image normal(w, h, 3), depth(w, h, 1), rgb(w, h, 3), clean(w, h, 3);
  std::mt19937 rng(3);
  std::normal_distribution<float> n(0.0f, 0.1f);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      normal.at(x, y, 2) = 1.0f;
      depth.at(x, y) = 1.0f;
      for (int c = 0; c < 3; ++c) {
        const float col = ((x / 3 + y / 3) % 2) ? 0.7f : 0.3f, ind = 0.3f, dir = x < w / 2 ? 1.0f : 0.2f;
        const float emit = (x > 80 && y < 8) ? 0.5f : 0.0f;
        lp.diffuse_color.at(x, y, c) = col;
        lp.diffuse_direct.at(x, y, c) = dir;
        lp.diffuse_indirect.at(x, y, c) = ind + n(rng);
        lp.glossy_color.at(x, y, c) = 0.1f;
        lp.glossy_direct.at(x, y, c) = 0.2f;
        clean.at(x, y, c) = col * (dir + ind) + 0.1f * 0.2f + emit;
        rgb.at(x, y, c) = col * (dir + lp.diffuse_indirect.at(x, y, c)) + 0.1f * 0.2f + emit;
      }
    }
  DenoiseOptions keep_direct;
  keep_direct.direct_sigma_space_px = 0;
  const Image out = denoise_light_paths(rgb, lp, normal, depth, keep_direct);
  const double before = rms(rgb, clean), after = rms(out, clean);
  EXPECT_LT(after, before / 3) << before << " -> " << after;
  // The shadow edge and the emissive patch (in no pass) come through: columns at the edge are as good as the rest.
  EXPECT_LT(rms(out, clean, w / 2 - 2, w / 2 + 2), 2.0 * after + 0.005);
  EXPECT_LT(rms(out, clean, 81, w), 2.0 * after + 0.005);
  // Unfiltered, the passes put the frame back together exactly (what they do not hold is added back).
  DenoiseOptions none = keep_direct;
  none.diameter_px = 1;
  none.sigma_space_px = 0.1;
  EXPECT_LT(rms(denoise_light_paths(rgb, lp, normal, depth, none), rgb), 1e-6);
}

TEST(RenderPost, TexturelessFractionOnFlatAndTexturedAlbedo) {
  const Synthetic s = synthetic(64, 64, 4, 0.0f, 1);
  EXPECT_EQ(textureless_fraction(s.albedo, s.depth), 0.0);
  EXPECT_EQ(textureless_fraction(constant(64, 64, 3, 0.5f), s.depth), 1.0);
  Image background = s.depth;
  for (float& v : background.data) v = 1e10f;  // no foreground: nothing to count
  EXPECT_EQ(textureless_fraction(s.albedo, background), 0.0);
}

TEST(RenderPost, CorrelationLengthOfASinusoidIsASixthOfItsPeriod) {
  for (double period : {12.0, 24.0, 60.0}) {
    Image g(600, 4, 1);
    for (int y = 0; y < 4; ++y)
      for (int x = 0; x < 600; ++x) g.at(x, y) = float(std::sin(2 * M_PI * x / period));
    // Autocorrelation cos(2 pi lag / P) = 0.5 at lag = P / 6.
    EXPECT_NEAR(correlation_length_px(g, 64), period / 6, 0.05 * period / 6 + 0.1) << period;
  }
}

TEST(RenderPost, CompareRendersMeasuresKnownNoiseAndBias) {
  const Synthetic s = synthetic(128, 64, 4, 0.0f, 1);
  const float sigma = 4.0f / 255.0f;  // 4 DN
  Synthetic a = synthetic(128, 64, 4, sigma, 11), b = synthetic(128, 64, 4, sigma, 12);
  const auto j = compare_renders(a.noisy, b.noisy, s.depth, &s.clean, &s.albedo);
  EXPECT_NEAR(j["all"]["noise_dn"].get<double>(), 4.0, 0.15);
  EXPECT_NEAR(j["all"]["bias_dn"].get<double>(), 0.0, 0.1);
  EXPECT_NEAR(j["all"]["error_rms_dn"].get<double>(), 4.0, 0.15);
  EXPECT_LT(j["all"]["systematic_rms_dn"].get<double>(), 0.5);  // pure noise: nothing shared by both seeds
  EXPECT_GT(j["edges"]["pixels"].get<int>(), 0);
  for (const auto& band : j["texture_power"])  // the noise cancels in the cross-power: the texture is all there
    EXPECT_NEAR(band["texture_power_ratio"].get<double>(), 1.0, 0.1) << band.dump();
}

TEST(RenderPost, CompareRendersSeparatesALocalBiasFromNoise) {
  // Both renders carry the same zero-mean pattern (what a denoiser that smooths away shading
  // would leave) plus their own noise: the mean bias is ~0, the systematic part is the pattern's RMS.
  const Synthetic s = synthetic(128, 64, 4, 0.0f, 1);
  const float sigma = 3.0f / 255.0f, amp = 2.0f / 255.0f;
  Synthetic a = synthetic(128, 64, 4, sigma, 21), b = synthetic(128, 64, 4, sigma, 22);
  for (Synthetic* r : {&a, &b})
    for (int y = 0; y < 64; ++y)
      for (int x = 0; x < 128; ++x)
        for (int c = 0; c < 3; ++c) r->noisy.at(x, y, c) += amp * float(std::sin(2 * M_PI * x / 16.0));
  const auto j = compare_renders(a.noisy, b.noisy, s.depth, &s.clean, &s.albedo);
  EXPECT_NEAR(j["all"]["bias_dn"].get<double>(), 0.0, 0.1);
  EXPECT_NEAR(j["all"]["systematic_rms_dn"].get<double>(), 2.0 / std::sqrt(2.0), 0.15);
  EXPECT_NEAR(j["all"]["error_rms_dn"].get<double>(), std::sqrt(9.0 + 2.0), 0.15);
  EXPECT_NEAR(j["all"]["noise_dn"].get<double>(), 3.0, 0.15);
}

}  // namespace
}  // namespace phasebench::render
