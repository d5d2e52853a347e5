// The leaderboard's numbers against independent calculations from their definitions (written here,
// not by calling metrics/): hand-built truths and outputs with known errors, PSNR and SSIM in sRGB,
// textured / textureless and edge / interior splits, per-bin errors, MAD, MAPE, AbsRel, delta1,
// top-1, +-1, the confusion matrix, and the aggregated intervals and ranks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "phasebench/benchmark/leaderboard.h"
#include "phasebench/benchmark/scoring.h"
#include "phasebench/core/rng.h"
#include "phasebench/simulate/optics.h"

namespace phasebench::bench {
namespace {
using nlohmann::json;

double srgb(double l) {  // IEC 61966-2-1, clamped to [0, 1]
  l = std::clamp(l, 0.0, 1.0);
  return l <= 0.0031308 ? 12.92 * l : 1.055 * std::pow(l, 1 / 2.4) - 0.055;
}

// SSIM of one channel straight from Wang et al. 2004 (11x11 Gaussian sigma 1.5, 'valid' windows).
double ssim_channel_brute(const Image& x, const Image& y, int c) {
  const int K = 11, R = 5;
  double g[K], sum = 0;
  for (int i = 0; i < K; ++i) sum += g[i] = std::exp(-double((i - R) * (i - R)) / (2 * 1.5 * 1.5));
  const double C1 = 1e-4, C2 = 9e-4;
  double total = 0;
  int n = 0;
  for (int cy = R; cy < x.height - R; ++cy)
    for (int cx = R; cx < x.width - R; ++cx) {
      double mx = 0, my = 0, vx = 0, vy = 0, cxy = 0;
      for (int a = 0; a < K; ++a)
        for (int b = 0; b < K; ++b) {
          const double w = g[a] * g[b] / (sum * sum);
          mx += w * srgb(x.at(cx + b - R, cy + a - R, c));
          my += w * srgb(y.at(cx + b - R, cy + a - R, c));
        }
      for (int a = 0; a < K; ++a)
        for (int b = 0; b < K; ++b) {
          const double w = g[a] * g[b] / (sum * sum);
          const double dx = srgb(x.at(cx + b - R, cy + a - R, c)) - mx, dy = srgb(y.at(cx + b - R, cy + a - R, c)) - my;
          vx += w * dx * dx, vy += w * dy * dy, cxy += w * dx * dy;
        }
      total += ((2 * mx * my + C1) * (2 * cxy + C2)) / ((mx * mx + my * my + C1) * (vx + vy + C2));
      ++n;
    }
  return total / n;
}

// Left half (x < 20) textured (a +-0.1 checkerboard around 0.3 linear), right half flat 0.25; the
// true Psi 2 on the left, 7 on the right.
Truth make_truth() {
  const int W = 40, H = 30;
  Truth t;
  t.aif = Image(W, H, 3);
  t.psi = Image(W, H, {"Psi"});
  t.depth = Image(W, H, {"Z"});
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      for (int c = 0; c < 3; ++c) t.aif.at(x, y, c) = x < 20 ? ((x + y) % 2 ? 0.4f : 0.2f) : 0.25f;
      t.psi.at(x, y) = x < 20 ? 2.0f : 7.0f;
    }
  // Texture by the definition: std of linear Rec. 709 luma over the clipped 15 x 15 window >= 0.004.
  t.textured = Image(W, H, 1);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      double s = 0, s2 = 0, n = 0;
      for (int yy = std::max(0, y - 7); yy <= std::min(H - 1, y + 7); ++yy)
        for (int xx = std::max(0, x - 7); xx <= std::min(W - 1, x + 7); ++xx) {
          const double l = 0.2126 * t.aif.at(xx, yy, 0) + 0.7152 * t.aif.at(xx, yy, 1) + 0.0722 * t.aif.at(xx, yy, 2);
          s += l, s2 += l * l, n += 1;
        }
      t.textured.at(x, y) = std::sqrt(std::max(0.0, s2 / n - (s / n) * (s / n))) >= 0.004 ? 1.0f : 0.0f;
    }
  // Edge band: within 16 px (Chebyshev) of the step between x = 19 and 20: 3 <= x <= 36.
  t.edge_band = Image(W, H, 1);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) t.edge_band.at(x, y) = (x >= 3 && x <= 36) ? 1.0f : 0.0f;
  return t;
}

TEST(Scoring, RestorationPsnrSsimSplitsAndBinsFromTheDefinitions) {
  Truth t = make_truth();
  EXPECT_EQ(depth_edge_band(t.psi, kEdgeBandPx).data, t.edge_band.data);  // the production band is the definition's
  Image out = t.aif;
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x) {
      out.at(x, y, 0) += x < 20 ? 0.05f : 0.02f;
      out.at(x, y, 2) -= (y % 3 == 0) ? 0.03f : 0.0f;
    }
  const ItemScore s = score_restore(t, out);
  auto psnr_over = [&](auto select) {
    double se = 0, n = 0;
    for (int y = 0; y < out.height; ++y)
      for (int x = 0; x < out.width; ++x)
        if (select(x, y))
          for (int c = 0; c < 3; ++c) se += std::pow(srgb(out.at(x, y, c)) - srgb(t.aif.at(x, y, c)), 2), n += 1;
    return 10 * std::log10(1 / (se / n));
  };
  EXPECT_NEAR(s.metrics.at("psnr_db"), psnr_over([](int, int) { return true; }), 1e-4);
  EXPECT_NEAR(s.metrics.at("psnr_textured_db"), psnr_over([&](int x, int y) { return t.textured.at(x, y) > 0.5f; }), 1e-4);
  EXPECT_NEAR(s.metrics.at("psnr_textureless_db"), psnr_over([&](int x, int y) { return t.textured.at(x, y) < 0.5f; }), 1e-4);
  EXPECT_NEAR(s.metrics.at("psnr_edge_db"), psnr_over([](int x, int) { return x >= 3 && x <= 36; }), 1e-4);
  EXPECT_NEAR(s.metrics.at("psnr_interior_db"), psnr_over([](int x, int) { return x < 3 || x > 36; }), 1e-4);
  const double ssim = (ssim_channel_brute(t.aif, out, 0) + ssim_channel_brute(t.aif, out, 1) + ssim_channel_brute(t.aif, out, 2)) / 3;
  EXPECT_NEAR(s.metrics.at("ssim"), ssim, 1e-5);
  // Per integer true Psi: the squared sRGB error summed over the bin's pixels (mean over channels).
  ASSERT_EQ(s.by_psi.size(), 2u);
  EXPECT_NEAR(10 * std::log10(s.by_psi.at(2).second / s.by_psi.at(2).first), psnr_over([](int x, int) { return x < 20; }), 1e-4);
  EXPECT_EQ(s.by_psi.at(7).second, 20.0 * 30);
  EXPECT_NEAR(10 * std::log10(s.by_psi_interior.at(7).second / s.by_psi_interior.at(7).first), psnr_over([](int x, int) { return x > 36; }), 1e-4);
  EXPECT_EQ(s.by_psi_interior.at(2).second, 3.0 * 30);
}

// An item simulated on a photograph's values ("photo_encoding": "values") is scored on the values:
// PSNR of the plain difference, no transfer curve.
TEST(Scoring, ValuesItemsAreScoredOnTheValues) {
  Truth t = make_truth();
  t.score_on_values = true;
  Image out = t.aif;
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x) out.at(x, y, 1) += (x + y) % 3 ? 0.04f : -0.02f;
  double se = 0;
  for (std::size_t i = 0; i < out.data.size(); ++i) se += std::pow(double(out.data[i]) - t.aif.data[i], 2);
  const ItemScore s = score_restore(t, out);
  EXPECT_NEAR(s.metrics.at("psnr_db"), 10 * std::log10(double(out.data.size()) / se), 1e-4);
  t.score_on_values = false;
  EXPECT_GT(std::abs(score_restore(t, out).metrics.at("psnr_db") - s.metrics.at("psnr_db")), 0.5);
}

// Pictures of a value-space set show the values (clipped), not their sRGB encoding; light is encoded.
TEST(Scoring, PicturesShowValuesAsTheyAreAndLightInSrgb) {
  Image img(3, 1, 3, 0.0f);
  img.at(0, 0, 0) = 0.2f;
  img.at(1, 0, 1) = 1.5f;
  img.at(2, 0, 2) = -0.1f;
  const Image v = display_rgb(img, true), l = display_rgb(img, false);
  EXPECT_FLOAT_EQ(v.at(0, 0, 0), 0.2f);
  EXPECT_FLOAT_EQ(v.at(1, 0, 1), 1.0f);
  EXPECT_FLOAT_EQ(v.at(2, 0, 2), 0.0f);
  EXPECT_NEAR(l.at(0, 0, 0), 1.055 * std::pow(0.2, 1 / 2.4) - 0.055, 1e-5);  // the sRGB formula
}

TEST(Scoring, DepthErrorsFromTheDefinitions) {
  Truth t = make_truth();
  const simulate::CameraConfig cam = simulate::load_camera("thesis-kowa");
  const simulate::Optics optics(cam);
  // Eq. 68 written out: 1/z = Psi lambda_ref / (pi R^2) + 1/z_focus.
  const double R = cam.aperture_radius_m(), lam = cam.psi_reference_wavelength_nm * 1e-9;
  auto depth = [&](double psi) {
    const double inv = psi * lam / (M_PI * R * R) + 1 / cam.focus_distance_m;
    return inv <= 0 ? INFINITY : 1 / inv;
  };
  Image est(t.psi.width, t.psi.height, {"Psi"});
  t.valid = Image(t.psi.width, t.psi.height, 1, 1.0f);
  Rng rng(3);
  for (int y = 0; y < est.height; ++y)
    for (int x = 0; x < est.width; ++x) {
      const double e = double(rng.below(9)) * 0.45 - 1.8;  // errors -1.8 ... 1.8
      est.at(x, y) = float(t.psi.at(x, y) + e + (x == 39 ? 6.0 : 0.0));  // the last column beyond Psi 10: the end class
      t.depth.at(x, y) = float(depth(t.psi.at(x, y)));
      if (y == 0) t.valid.at(x, y) = 0;  // invalid truth: not scored
    }
  const ItemScore s = score_depth(t, est, optics);
  double mad = 0, rel = 0, n = 0, top1 = 0, pm1 = 0, d1 = 0, mad_tex = 0, n_tex = 0, mad_edge = 0, n_edge = 0;
  std::vector<std::uint64_t> cm(15 * 15, 0);
  for (int y = 1; y < est.height; ++y)
    for (int x = 0; x < est.width; ++x) {
      const double p = est.at(x, y), g = t.psi.at(x, y), err = std::fabs(p - g);
      const double ze = depth(p), zg = depth(g);
      const int cp = std::clamp(int(std::lround(p)), -4, 10) + 4, cg = std::clamp(int(std::lround(g)), -4, 10) + 4;
      mad += err, rel += std::fabs(ze - zg) / zg, n += 1;
      top1 += cp == cg, pm1 += std::abs(cp - cg) <= 1, d1 += std::max(ze / zg, zg / ze) < 1.25;
      ++cm[std::size_t(cg) * 15 + std::size_t(cp)];
      if (t.textured.at(x, y) > 0.5f) mad_tex += err, ++n_tex;
      if (x >= 3 && x <= 36) mad_edge += err, ++n_edge;
    }
  EXPECT_NEAR(s.metrics.at("mad_psi"), mad / n, 1e-6);
  EXPECT_NEAR(s.metrics.at("mape_percent"), 100 * rel / n, 1e-4);
  EXPECT_NEAR(s.metrics.at("abs_rel"), rel / n, 1e-6);
  EXPECT_NEAR(s.metrics.at("delta1"), d1 / n, 1e-12);
  EXPECT_NEAR(s.metrics.at("top1"), top1 / n, 1e-12);
  EXPECT_NEAR(s.metrics.at("within1"), pm1 / n, 1e-12);
  EXPECT_NEAR(s.metrics.at("mad_psi_textured"), mad_tex / n_tex, 1e-6);
  EXPECT_NEAR(s.metrics.at("mad_psi_edge"), mad_edge / n_edge, 1e-6);
  ASSERT_TRUE(s.confusion.has_value());
  for (int a = 0; a < 15; ++a)
    for (int b = 0; b < 15; ++b) EXPECT_EQ(s.confusion->at(a, b), cm[std::size_t(a) * 15 + std::size_t(b)]) << a << " " << b;
}

// Aggregates: n, mean, median and a 95 % percentile bootstrap interval of the mean (2000 resamples,
// the suite's seed), ranks by error and by speed, the Pareto front.
TEST(Scoring, LeaderboardAggregatesIntervalsRanksAndPareto) {
  Suite suite;
  suite.seed = 7;
  RunResult run;
  auto entry = [](const std::string& m, std::vector<double> psnr, double sec) {
    Entry e;
    e.dataset = "d";
    e.method = m;
    e.task = methods::Task::Restore;
    e.description = {{"id", m}};
    e.metric["psnr_db"] = std::move(psnr);
    e.seconds_per_mpix = {sec, sec};
    return e;
  };
  run.datasets.push_back({"d", "d", simulate::load_camera("thesis-kowa"), 5, "all", json()});
  run.entries.push_back(entry("skewed", {20, 20, 30, 30, 30}, 1.0));  // mean 26, median 30
  run.entries.push_back(entry("fast", {21, 21, 21, 21, 21}, 0.1));
  run.entries.push_back(entry("slow-bad", {19, 19, 19, 19, NAN}, 2.0));  // NaN items are not aggregated
  const json lb = make_leaderboard(suite, run, {{"commit", "x"}});
  const auto& e = lb["entries"];
  const json& m = e[0]["metrics"]["psnr_db"];
  EXPECT_EQ(m["n"], 5);
  EXPECT_DOUBLE_EQ(m["mean"].get<double>(), 26.0);
  EXPECT_DOUBLE_EQ(m["median"].get<double>(), 30.0);
  // The percentile bootstrap by its definition, with the same generator and seed.
  std::vector<double> v{20, 20, 30, 30, 30}, means;
  Rng rng(7);
  for (int b = 0; b < 2000; ++b) {
    double s = 0;
    for (int i = 0; i < 5; ++i) s += v[rng.below(5)];
    means.push_back(s / 5);
  }
  std::sort(means.begin(), means.end());
  EXPECT_DOUBLE_EQ(m["ci95"][0].get<double>(), means[std::size_t(0.025 * 1999 + 0.5)]);
  EXPECT_DOUBLE_EQ(m["ci95"][1].get<double>(), means[std::size_t(0.975 * 1999 + 0.5)]);
  EXPECT_LT(m["ci95"][0].get<double>(), 26.0);
  EXPECT_EQ(e[1]["metrics"]["psnr_db"]["ci95"][0], 21.0);  // constant values: a point interval
  EXPECT_EQ(e[2]["metrics"]["psnr_db"]["n"], 4);
  EXPECT_EQ(e[0]["rank_error"], 1);
  EXPECT_EQ(e[1]["rank_error"], 2);
  EXPECT_EQ(e[2]["rank_error"], 3);
  EXPECT_EQ(e[1]["rank_speed"], 1);
  EXPECT_TRUE(e[0]["pareto"].get<bool>());   // most accurate
  EXPECT_TRUE(e[1]["pareto"].get<bool>());   // fastest
  EXPECT_FALSE(e[2]["pareto"].get<bool>());  // slower and worse than both
}

}  // namespace
}  // namespace phasebench::bench
