// FCN depth: the differentiable optics layer against simulate/'s PSFs and finite differences, the
// in-graph imaging against brute force and simulate's mosaic, training that lowers the loss (patch
// classifier and FCN), determinism, model files, and inference on hard inputs.
#include <gtest/gtest.h>
#include <omp.h>

#include <ATen/CPUGeneratorImpl.h>

#include <filesystem>
#include <fstream>

#include "phasebench/core/error.h"
#include "phasebench/core/parallel.h"
#include "phasebench/core/image_io.h"
#include "phasebench/core/json_fields.h"
#include "phasebench/core/npy.h"
#include "phasebench/core/rng.h"
#include "phasebench/core/sha256.h"
#include "phasebench/methods/fcn/evaluate.h"
#include "phasebench/methods/fcn/methods.h"
#include "phasebench/methods/fcn/train.h"
#include "phasebench/metrics/texture.h"
#include "phasebench/simulate/dataset.h"
#include "phasebench/simulate/optics.h"
#include "phasebench/simulate/sensor.h"

namespace phasebench::fcn {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

const fs::path kShared = PHASEBENCH_SHARED_DATA;

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("phasebench_fcn_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

double max_abs_diff(const torch::Tensor& a, const std::vector<double>& b) {
  const torch::Tensor t = a.contiguous().to(torch::kFloat64);
  double m = 0;
  for (std::size_t i = 0; i < b.size(); ++i) m = std::max(m, std::fabs(t.data_ptr<double>()[i] - b[i]));
  return m;
}

TEST(FcnOptics, HardEdgesReproduceSimulatePsfs) {
  for (const char* cam : {"thesis-kowa", "clear", "thesis-3ring"}) {
    const simulate::CameraConfig c = simulate::load_camera(cam);
    const simulate::Optics optics(c);
    if (!optics.radially_symmetric()) continue;
    for (int size : {33, 65}) {
      OpticsLayerOptions o;
      o.kernel_px = size;
      OpticsLayer layer(c, o);
      const std::vector<double> psis = {-4, -0.7, 0, 3.3, 10};
      const torch::Tensor k = layer->forward(torch::tensor(psis, torch::kFloat64), false);
      for (std::size_t i = 0; i < psis.size(); ++i)
        for (int ch = 0; ch < optics.channel_count(); ++ch) {
          const simulate::Kernel ref = optics.channel_psf_raw(ch, psis[i], size);
          EXPECT_LE(max_abs_diff(k[std::int64_t(i)][ch].flatten(), ref.v), 1e-5) << cam << " size " << size << " Psi " << psis[i];
          // And to rounding, far inside the issue's 1e-5:
          EXPECT_LE(max_abs_diff(k[std::int64_t(i)][ch].flatten(), ref.v), 1e-12);
        }
      // Normalised kernels sum to one.
      const torch::Tensor kn = layer->forward(torch::tensor(psis, torch::kFloat64));
      EXPECT_NEAR(kn.sum({2, 3}).min().item<double>(), 1.0, 1e-12);
      EXPECT_NEAR(kn.sum({2, 3}).max().item<double>(), 1.0, 1e-12);
    }
  }
}

TEST(FcnOptics, SoftEdgesConvergeToHardAsTheWidthShrinks) {
  // Hard edges integrated exactly (simulate) against logistic edges on panel nodes: the gap
  // shrinks with the width (first order in the width: the logistic's odd part cancels).
  const simulate::CameraConfig c = simulate::load_camera("thesis-kowa");
  OpticsLayerOptions h;
  h.kernel_px = 33;
  OpticsLayer hard(c, h);
  const torch::Tensor psi = torch::tensor(std::vector<double>{0, 6}, torch::kFloat64);
  const torch::Tensor ref = hard->forward(psi);
  double prev = 1e9;
  for (double w : {0.02, 0.005, 0.001}) {
    OpticsLayerOptions s = h;
    s.edge_width = w;
    s.panels = 100;
    s.nodes_per_panel = 24;
    OpticsLayer soft(c, s);
    const double d = (soft->forward(psi) - ref).abs().max().item<double>();
    EXPECT_LT(d, prev) << "width " << w;
    prev = d;
  }
  EXPECT_LT(prev, 1e-3);  // of PSF values up to ~0.05
}

TEST(FcnOptics, GradientsMatchFiniteDifferences) {
  const simulate::CameraConfig c = simulate::load_camera("thesis-kowa");
  OpticsLayerOptions o;
  o.kernel_px = 21;
  o.edge_width = 0.02;
  OpticsLayer layer(c, o);
  const torch::Tensor psi = torch::tensor(std::vector<double>{-2, 4, 9}, torch::kFloat64);
  const torch::Tensor wts = torch::rand({3, 3, 21, 21}, torch::TensorOptions().dtype(torch::kFloat64));
  auto loss = [&] { return (layer->forward(psi) * wts).sum(); };
  ASSERT_TRUE(layer->radii.requires_grad());
  ASSERT_TRUE(layer->phases.requires_grad());
  layer->zero_grad();
  loss().backward();
  const torch::Tensor gr = layer->radii.grad().clone(), gp = layer->phases.grad().clone();
  torch::NoGradGuard ng;
  const double h = 1e-6;
  for (auto [param, grad, name] : {std::tuple{layer->radii, gr, "radius"}, std::tuple{layer->phases, gp, "phase"}})
    for (std::int64_t i = 0; i < param.numel(); ++i) {
      const double v = param[i].item<double>();
      param[i] = v + h;
      const double up = loss().item<double>();
      param[i] = v - h;
      const double dn = loss().item<double>();
      param[i] = v;
      const double fd = (up - dn) / (2 * h), ad = grad[i].item<double>();
      EXPECT_NEAR(ad, fd, 1e-6 * std::max(1.0, std::fabs(fd))) << name << " " << i;
    }
  // The rim (radius 1) is not a learnable edge: no gradient there.
  EXPECT_EQ(gr[gr.numel() - 1].item<double>(), 0.0);
}

TEST(FcnOptics, FftImagingEqualsDirectConvolution) {
  torch::manual_seed(3);
  const int P = 6, k = 5, S = P + k - 1 + 2;  // a margin beyond the minimum
  const torch::Tensor ctx = torch::rand({2, 3, S, S});
  const torch::Tensor ker = torch::rand({2, 3, k, k});
  const torch::Tensor out = image_contexts(ctx, ker, P);
  const int o = (S - P) / 2;
  auto c = ctx.accessor<float, 4>();
  auto kk = ker.accessor<float, 4>();
  for (int b = 0; b < 2; ++b)
    for (int ch = 0; ch < 3; ++ch)
      for (int y = 0; y < P; ++y)
        for (int x = 0; x < P; ++x) {
          double s = 0;  // out(p) = sum_m k[m] x[p + half - m] (convolution)
          for (int my = 0; my < k; ++my)
            for (int mx = 0; mx < k; ++mx) s += kk[b][ch][my][mx] * c[b][ch][o + y + k / 2 - my][o + x + k / 2 - mx];
          EXPECT_NEAR(out[b][ch][y][x].item<double>(), s, 1e-4);
        }
  EXPECT_THROW(image_contexts(ctx, ker, S), UsageError);
}

TEST(FcnOptics, BayerAndReadoutMatchSimulate) {
  Rng rng(5);
  Image rgb(6, 4, {"R", "G", "B"});
  for (auto& v : rgb.data) v = float(rng.uniform());
  torch::Tensor t = torch::from_blob(rgb.data.data(), {1, 3, 4, 6}, torch::kFloat32).clone();
  for (auto cfa : {simulate::Cfa::RGGB, simulate::Cfa::GRBG, simulate::Cfa::GBRG, simulate::Cfa::BGGR}) {
    const Image ref = simulate::mosaic(rgb, cfa);
    const torch::Tensor m = bayer_mosaic(t, cfa);
    for (int y = 0; y < 4; ++y)
      for (int x = 0; x < 6; ++x) EXPECT_FLOAT_EQ(m[0][0][y][x].item<float>(), ref.at(x, y));
  }
  torch::Generator g = at::detail::createCPUGenerator(1);
  const torch::Tensor q = sensor_readout(torch::full({1, 1, 2, 2}, 0.31f), 0, 8, g);
  EXPECT_NEAR(q[0][0][0][0].item<float>(), std::round(0.31 * 255) / 255, 1e-7);
  const torch::Tensor n = sensor_readout(torch::full({1, 1, 200, 200}, 0.5f), 3, 8, g);
  EXPECT_NEAR((n - 0.5).std().item<double>() * 255, std::sqrt(9 + 1.0 / 12), 0.1);  // AWGN + rounding
}

// A small patches set with clean contexts: two natural images, three classes.
fs::path small_patches_set() {
  static fs::path dir;
  if (!dir.empty()) return dir;
  dir = temp_dir("patches");
  json spec = {{"kind", "patches"}, {"name", "fcn-test"}, {"camera", "thesis-kowa"},
               {"sources", {(kShared / "natural").string()}},
               {"patches_per_image", 12}, {"context_px", 16}, {"psi", {-4, 3, 10}}, {"train_fraction", 0.5}, {"seed", 3}};
  simulate::build_dataset(simulate::parse_dataset_spec(spec), dir);
  return dir;
}

NetSpec three_classes() {
  NetSpec n;
  n.widths = {8, 16, 16, 16};
  n.class_psi = {-4, 3, 10};
  return n;
}

TEST(FcnTrain, PatchesSetCarriesTheCleanContext) {
  const fs::path d = small_patches_set();
  const PatchContexts train = load_contexts(d, "train");
  EXPECT_EQ(train.patch_px, 32);
  EXPECT_EQ(train.contexts.size(2), 64);
  EXPECT_GE(train.contexts.size(0), 40);
  // The context's centre is the unrotated clean patch.
  const NpyArray clean = read_npy(d / "patches" / "train_clean.npy");
  const float* c0 = clean.as<float>();
  for (int y = 0; y < 32; y += 7)
    for (int x = 0; x < 32; x += 5) EXPECT_FLOAT_EQ(train.contexts[0][1][16 + y][16 + x].item<float>(), c0[(1 * 32 + y) * 32 + x]);
}

TEST(FcnTrain, ClassifierLossFallsAndIsDeterministic) {
  const fs::path d = small_patches_set();
  const PatchContexts train = load_contexts(d, "train"), test = load_contexts(d, "test");
  const simulate::CameraConfig cam = simulate::load_camera("thesis-kowa");
  auto run = [&](std::uint64_t seed, double edge_width, int epochs) {
    torch::manual_seed(seed);
    DepthNet net(three_classes());
    OpticsLayerOptions o;
    o.kernel_px = 33;
    o.edge_width = edge_width;
    o.learn_phases = edge_width > 0;
    OpticsLayer optics(cam, o);
    ClassifierOptions co;
    co.batch = 8;
    co.decay = 1;
    co.learning_rate = 3e-3;
    const ClassifierReport r = train_classifier(net, optics, train, test, co, cam.sensor.cfa, 3, seed, epochs, {}, false);
    return std::tuple{r, net, optics};
  };
  auto [r1, net1, optics1] = run(7, 0, 12);
  ASSERT_EQ(r1.train_loss.size(), 12u);
  const auto& l = r1.train_loss;  // per-epoch losses are noisy on so few patches: compare means
  EXPECT_LT((l[9] + l[10] + l[11]) / 3, 0.93 * (l[0] + l[1]) / 2);
  EXPECT_GT(r1.test_top1.back(), 0.4);  // chance: 1/3
  auto [r2, net2, optics2] = run(7, 0, 12);
  EXPECT_EQ(r1.train_loss, r2.train_loss);
  const auto p1 = net1->parameters(), p2 = net2->parameters();
  for (std::size_t i = 0; i < p1.size(); ++i) EXPECT_TRUE(torch::equal(p1[i], p2[i]));
  // With soft edges the mask learns too and stays a valid mask.
  auto [r3, net3, optics3] = run(7, 0.02, 1);
  const simulate::RingMask m = optics3->mask();
  EXPECT_NE(m.phases_rad, cam.mask.phases_rad);
  EXPECT_NE(m.radii[0], cam.mask.radii[0]);
  EXPECT_EQ(m.radii.back(), 1.0);  // the rim stays
  for (std::size_t i = 1; i < m.radii.size(); ++i) EXPECT_LT(m.radii[i - 1], m.radii[i]);
}

TEST(FcnTrain, ClassifierResumesFromItsCheckpoint) {
  const fs::path d = small_patches_set(), w = temp_dir("resume");
  const PatchContexts train = load_contexts(d, "train", 8), test = load_contexts(d, "test", 8);
  const simulate::CameraConfig cam = simulate::load_camera("thesis-kowa");
  OpticsLayerOptions o;
  o.kernel_px = 33;
  ClassifierOptions co;
  co.batch = 8;
  auto fresh = [&] {
    torch::manual_seed(1);
    return std::pair{DepthNet(three_classes()), OpticsLayer(cam, o)};
  };
  auto [a, oa] = fresh();
  const ClassifierReport ra = train_classifier(a, oa, train, test, co, cam.sensor.cfa, 3, 5, 3, {}, false);
  // A run stopped after 2 of 3 epochs (max_steps: the steps of two epochs), then the same schedule
  // rerun: it resumes after epoch 2 and ends where the uninterrupted run ended.
  auto [c, oc] = fresh();
  ClassifierOptions stop2 = co;
  stop2.max_steps = 2 * ((train.contexts.size(0) * 3 + 7) / 8);
  train_classifier(c, oc, train, test, stop2, cam.sensor.cfa, 3, 5, 3, w / "d.pt", false);
  auto [e, oe] = fresh();
  const ClassifierReport re = train_classifier(e, oe, train, test, co, cam.sensor.cfa, 3, 5, 3, w / "d.pt", false);
  EXPECT_EQ(re.resumed_from_epoch, 2);
  EXPECT_EQ(re.train_loss, ra.train_loss);
  const auto pa = a->parameters(), pe = e->parameters();
  for (std::size_t i = 0; i < pa.size(); ++i) EXPECT_TRUE(torch::equal(pa[i], pe[i]));
  // The batch-norm statistics too: the whole-frame stages key their checkpoints by this state.
  const auto ba = a->buffers(), be = e->buffers();
  ASSERT_EQ(ba.size(), be.size());
  for (std::size_t i = 0; i < ba.size(); ++i) EXPECT_TRUE(torch::equal(ba[i], be[i]));
  // The same schedule and count on other contexts (the test split) must not resume those weights.
  auto [g, og] = fresh();
  ASSERT_EQ(test.contexts.size(0), train.contexts.size(0));
  ASSERT_FALSE(torch::equal(test.contexts, train.contexts));
  EXPECT_EQ(train_classifier(g, og, test, test, co, cam.sensor.cfa, 3, 5, 3, w / "d.pt", false).resumed_from_epoch, 0);
  fs::remove_all(w);
}

// A tiny images set from a synthetic RGB-D scene in the render/ layout: a textured frame whose
// depth steps through three Psi bands.
constexpr double PINNED_FIXED_MAD_D = 4.0074, PINNED_FIXED_MAD_C = 3.6522, PINNED_FIXED_TOP1 = 0.4268;
constexpr double PINNED_LEARNED_MAD_D = 3.9422, PINNED_LEARNED_MAD_C = 3.5602, PINNED_LEARNED_TOP1 = 0.3639;
constexpr double PINNED_FIXED180_MAD_D = 6.0575, PINNED_FIXED180_MAD_C = 5.7389, PINNED_FIXED180_TOP1 = 0.3086;
constexpr double PINNED_LEARNED180_MAD_D = 4.2575, PINNED_LEARNED180_MAD_C = 3.9306, PINNED_LEARNED180_TOP1 = 0.4198;
constexpr double PINNED_FIXEDFT180_MAD_D = 6.3346, PINNED_FIXEDFT180_MAD_C = 5.8004, PINNED_FIXEDFT180_TOP1 = 0.3141;
constexpr double PINNED_LEARNEDFT180_MAD_D = 4.3202, PINNED_LEARNEDFT180_MAD_C = 3.7284, PINNED_LEARNEDFT180_TOP1 = 0.4201;
constexpr double PINNED_FIXEDCLS180_MAD_D = 6.0048, PINNED_FIXEDCLS180_MAD_C = 5.4095, PINNED_FIXEDCLS180_TOP1 = 0.3343;
constexpr double PINNED_LEARNEDCLS180_MAD_D = 4.2623, PINNED_LEARNEDCLS180_MAD_C = 3.6485, PINNED_LEARNEDCLS180_TOP1 = 0.4549;
fs::path small_images_set(const std::string& camera = "thesis-kowa", const std::string& photo_name = "astronaut.png") {
  static std::map<std::string, fs::path> made;
  fs::path& dir = made[camera + "|" + photo_name];
  if (!dir.empty()) return dir;
  const fs::path src = temp_dir("rgbd");
  const simulate::CameraConfig cam = simulate::load_camera("thesis-kowa");
  const simulate::Optics optics(cam);
  const Image photo = read_image(kShared / "natural" / photo_name);
  for (int s = 0; s < 2; ++s) {
    Image rgb(192, 96, {"R", "G", "B"}), z(192, 96, {"Z"});
    for (int y = 0; y < 96; ++y)
      for (int x = 0; x < 192; ++x) {
        for (int c = 0; c < 3; ++c) rgb.at(x, y, c) = photo.at(x + 100 * s, y + 200, c);
        const double psi = x < 64 ? -4 : x < 128 ? 3 : 10;
        z.at(x, y) = float(optics.depth_from_psi(psi));
      }
    fs::create_directories(src / ("scene" + std::to_string(s)));
    write_image(src / ("scene" + std::to_string(s)) / "rgb.exr", rgb);
    write_image(src / ("scene" + std::to_string(s)) / "depth.exr", z);
  }
  dir = temp_dir("images" + std::to_string(made.size()));
  json spec = {{"kind", "images"}, {"name", "fcn-test-images"}, {"camera", camera}, {"sources", {src.string()}},
               {"train_fraction", 0.5}, {"seed", 2}};
  simulate::build_dataset(simulate::parse_dataset_spec(spec), dir);
  return dir;
}

// The whole-frame stages share the checkpoint rule: a finished run on its own frames resumes (no
// new steps, the same losses); the same schedule and frame count on other frames starts afresh.
// Whole-frame stage options for the small images set: 64-px crops, batch 4, a constant rate of 3e-3.
FcnOptions small_frame_options(int epochs, int crops_per_item) {
  FcnOptions fo;
  fo.epochs = epochs;
  fo.batch = 4;
  fo.crop_px = 64;
  fo.crops_per_item = crops_per_item;
  fo.learning_rate = 3e-3;
  fo.decay = 1;
  return fo;
}

TEST(FcnTrain, WholeFrameStageResumesOnlyOnItsOwnFrames) {
  const ImageSet a = load_image_set(small_images_set(), "train");
  const ImageSet b = load_image_set(small_images_set("thesis-kowa", "rocket.jpg"), "train");
  ASSERT_EQ(a.raw.size(), b.raw.size());
  const fs::path w = temp_dir("frame-resume");
  FcnOptions fo;
  fo.epochs = 2;
  fo.batch = 4;
  fo.crop_px = 64;
  fo.crops_per_item = 4;
  auto run = [&](const ImageSet& set, std::uint64_t init = 4) {
    torch::manual_seed(init);
    DepthNet net(three_classes());
    return train_fcn_discrete(net, set, fo, 3, w / "fcn.pt", false);
  };
  const FcnReport first = run(a), again = run(a), other = run(b);
  EXPECT_EQ(again.train_loss, first.train_loss);
  EXPECT_EQ(again.steps, first.steps);
  ASSERT_EQ(other.train_loss.size(), first.train_loss.size());
  EXPECT_NE(other.train_loss, first.train_loss);
  // Nor on its own frames from another start (a retrained classifier) or with another crop size.
  const FcnReport base = run(a), restarted = run(a, 5);
  EXPECT_EQ(base.train_loss, first.train_loss);  // recomputed: `other` replaced the checkpoint
  EXPECT_NE(restarted.train_loss, first.train_loss);
  EXPECT_EQ(run(a, 5).train_loss, restarted.train_loss);  // and that one resumes
  fo.crop_px = 32;
  const FcnReport cropped = run(a);
  EXPECT_NE(cropped.train_loss, first.train_loss);
  fs::remove_all(w);
}

// The continuous stage with the class loss (continuous.class_loss_weight): the training loss is the
// L1 loss plus the weight times a cross entropy that does not depend on the weight (the seed's crops),
// so at a learning rate too small to move the weights the loss is affine in the weight; weight 0 is
// the stage without it; a checkpoint written at one weight is not resumed at another.
TEST(FcnTrain, ContinuousClassLossIsAddedWithItsWeight) {
  const ImageSet train = load_image_set(small_images_set(), "train");
  const FcnOptions fo = small_frame_options(2, 4);
  auto run = [&](double weight, double lr, const fs::path& checkpoint = {}) {
    torch::manual_seed(2);
    DepthNet net(three_classes());
    train_fcn_discrete(net, train, fo, 3, {}, false);
    fit_regression_head(net, train, 4);
    ContinuousOptions co;
    co.epochs = 2;
    co.learning_rate = lr;
    co.pretrained_factor = 1;
    co.class_loss_weight = weight;
    return train_fcn_continuous(net, train, co, fo, 5, checkpoint, false).train_loss;
  };
  const std::vector<double> l0 = run(0, 1e-12), lh = run(0.5, 1e-12), l1 = run(1, 1e-12);
  ASSERT_EQ(l0.size(), 2u);
  ASSERT_EQ(lh.size(), 2u);
  ASSERT_EQ(l1.size(), 2u);
  for (std::size_t i = 0; i < l0.size(); ++i) {
    const double ce_half = (lh[i] - l0[i]) / 0.5, ce_one = l1[i] - l0[i];
    EXPECT_GT(ce_one, 0.05) << i;                // a cross entropy of a 3-class map, not 0
    EXPECT_LT(ce_one, std::log(3.0) * 3) << i;   // nor more than a few times the uniform guess
    EXPECT_NEAR(ce_half, ce_one, 1e-4 * ce_one) << i;
  }
  const fs::path w = temp_dir("continuous-class-loss");
  const std::vector<double> plain = run(0, 1e-3, w / "c.pt");
  const std::vector<double> with_class = run(0.5, 1e-3, w / "c.pt");
  EXPECT_NE(with_class, plain);
  EXPECT_EQ(with_class, run(0.5, 1e-3));  // trained afresh, not resumed from the weight-0 checkpoint
  EXPECT_EQ(run(0.5, 1e-3, w / "c.pt"), with_class);  // and its own checkpoint resumes
  fs::remove_all(w);
}

// The two-hot loss against torch's nll_loss at class centres and against the hand-written two-class
// cross entropy between them; out-of-range Psi clamps to the end class; left-out and non-finite
// pixels carry no weight.
TEST(FcnTrain, TwoHotTargetsSplitBetweenNeighbouringClasses) {
  std::vector<double> cp;
  for (int k = -4; k <= 10; ++k) cp.push_back(k);
  const std::int64_t C = 15;
  torch::manual_seed(3);
  const torch::Tensor logp = torch::log_softmax(torch::randn({2, C, 3, 4}), 1);
  const torch::Tensor weight = torch::rand({C}) + 0.5;
  torch::Tensor cls = torch::randint(0, C, {2, 1, 3, 4}, torch::kInt64);
  torch::Tensor valid = torch::ones({2, 1, 3, 4});
  valid[0][0][1][2] = 0;
  valid[1][0][2][3] = 0;
  const torch::Tensor psi = cls.to(torch::kFloat32) - 4;
  const torch::Tensor torch_nll = torch::nn::functional::nll_loss(
      logp, torch::where(valid > 0.5, cls, torch::full_like(cls, -100)).squeeze(1),
      torch::nn::functional::NLLLossFuncOptions().ignore_index(-100).weight(weight));
  EXPECT_NEAR(two_hot_loss(logp, psi, valid, cp, weight).item<double>(), torch_nll.item<double>(), 1e-5);
  // A NaN Psi on a pixel marked valid is left out too (no NaN loss).
  torch::Tensor psi_nan = psi.clone();
  psi_nan[0][0][0][0] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_TRUE(std::isfinite(two_hot_loss(logp, psi_nan, valid, cp, weight).item<double>()));

  // One pixel: Psi 3.3 lies between classes 3 (index 7) and 4 (index 8), 0.7 / 0.3.
  const torch::Tensor lp = torch::log_softmax(torch::randn({1, C, 1, 1}), 1);
  const torch::Tensor ones = torch::ones({C});
  const torch::Tensor v1 = torch::ones({1, 1, 1, 1});
  auto at = [&](int c) { return lp[0][c][0][0].item<double>(); };
  auto loss_at = [&](float p) { return two_hot_loss(lp, torch::full({1, 1, 1, 1}, p), v1, cp, ones).item<double>(); };
  EXPECT_NEAR(loss_at(3.3f), -(0.7 * at(7) + 0.3 * at(8)), 1e-5);
  EXPECT_NEAR(loss_at(9.75f), -(0.25 * at(13) + 0.75 * at(14)), 1e-5);
  EXPECT_NEAR(loss_at(-6.0f), -at(0), 1e-6);
  EXPECT_NEAR(loss_at(12.0f), -at(14), 1e-6);
  EXPECT_NEAR(loss_at(10.0f), -at(14), 1e-6);
}

TEST(FcnTrain, FcnDiscreteAndContinuousLossesFall) {
  const fs::path d = small_images_set();
  const ImageSet train = load_image_set(d, "train");
  torch::manual_seed(2);
  DepthNet net(three_classes());
  const FcnOptions fo = small_frame_options(6, 8);
  const FcnReport r = train_fcn_discrete(net, train, fo, 3, {}, false);
  ASSERT_EQ(r.train_loss.size(), 6u);
  EXPECT_LT(r.train_loss.back(), 0.8 * r.train_loss.front());
  const double fit = fit_regression_head(net, train, 4);
  EXPECT_TRUE(std::isfinite(fit));
  // The per-epoch loss is the mean over that epoch's random crops, so it moves with the crops as much
  // as with the training: compare against the same crops seen by a copy of the net that does not learn.
  DepthNet frozen(three_classes());
  {
    torch::NoGradGuard no_grad;
    const auto params = net->named_parameters();
    for (auto& q : frozen->named_parameters()) q.value().copy_(params[q.key()]);
    const auto buffers = net->named_buffers();
    for (auto& q : frozen->named_buffers()) q.value().copy_(buffers[q.key()]);
  }
  ContinuousOptions co;
  co.epochs = 10;
  co.learning_rate = 0;
  const FcnReport still = train_fcn_continuous(frozen, train, co, fo, 5, {}, false);
  co.learning_rate = 1e-2;
  const FcnReport rc = train_fcn_continuous(net, train, co, fo, 5, {}, false);
  ASSERT_EQ(rc.train_loss.size(), std::size_t(co.epochs));
  ASSERT_EQ(still.train_loss.size(), std::size_t(co.epochs));
  EXPECT_NEAR(rc.train_loss.front(), still.train_loss.front(), 0.1 * still.train_loss.front());  // the same crops
  double learned = 0, not_learned = 0;
  for (int i = co.epochs - 3; i < co.epochs; ++i) {
    EXPECT_LT(rc.train_loss[std::size_t(i)], still.train_loss[std::size_t(i)]) << "epoch " << i + 1;
    learned += rc.train_loss[std::size_t(i)];
    not_learned += still.train_loss[std::size_t(i)];
  }
  // Measured 0.93 (3.62 against 3.89). What learns is the pre-trained layers at lr x pretrained_factor:
  // with them frozen the ratio is 0.998, with the least-squares head frozen still 0.93.
  EXPECT_LT(learned, 0.95 * not_learned);
  EXPECT_LT(rc.train_loss.front(), fit * 1.5);  // the L1 fine-tuning starts near the least-squares fit
  // The evaluation's numbers against the same quantities computed here from the model's outputs on
  // the test frame (classes by the nearest class Psi, depth by Eq. 68 written out).
  const simulate::CameraConfig cam = simulate::load_camera("thesis-kowa");
  DepthModel m{net, cam, true, {}, {}, false};
  const FcnEvaluation e = evaluate_fcn(m, d, "test");
  EXPECT_EQ(e.pixels, std::size_t(192 * 96));
  fs::path item;
  for (const auto& it : fs::directory_iterator(d / "items"))
    if (load_json_file((it.path() / "meta.json").string()).value("source", std::string()).find("scene1") != std::string::npos) item = it.path();
  ASSERT_FALSE(item.empty());
  const Image raw = read_image(item / "raw.png"), truth = read_image(item / "psi.exr"), depth = read_image(item / "depth.exr");
  const DepthEstimate disc = estimate_depth(m, raw, Output::Discrete), cont = estimate_depth(m, raw, Output::Continuous);
  const std::vector<double> cp = three_classes().class_psi;
  auto cls = [&](double p) {
    int best = 0;
    for (int k = 1; k < int(cp.size()); ++k)
      if (std::fabs(p - cp[std::size_t(k)]) < std::fabs(p - cp[std::size_t(best)])) best = k;
    return best;
  };
  const double R = cam.aperture_radius_m(), lam = cam.psi_reference_wavelength_nm * 1e-9;
  double mad_d = 0, mad_c = 0, top1 = 0, rel = 0;
  const double n = double(truth.data.size());
  for (std::size_t i = 0; i < truth.data.size(); ++i) {
    const double t = truth.data[i], pd = disc.psi.data[i], pc = cont.psi.data[i];
    mad_d += std::fabs(pd - t), mad_c += std::fabs(pc - t), top1 += cls(pd) == cls(t);
    const double z = 1 / (pd * lam / (M_PI * R * R) + 1 / cam.focus_distance_m);
    rel += std::fabs(z - depth.data[i]) / depth.data[i];
  }
  EXPECT_NEAR(e.mad_discrete, mad_d / n, 1e-5);
  EXPECT_NEAR(e.mad_continuous, mad_c / n, 1e-5);
  EXPECT_NEAR(e.confusion.top1(), top1 / n, 1e-12);
  EXPECT_NEAR(e.mape_discrete, 100 * rel / n, 1e-3);
  // Edges vs interiors: the band by brute force (every pixel within 16 px, Chebyshev, of a pixel
  // whose 4-neighbour differs by more than 0.5 in true Psi), errors of the continuous output.
  const int W = truth.width, H = truth.height;
  std::vector<std::pair<int, int>> steps;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x)
      for (const auto& [dx, dy] : {std::pair{1, 0}, std::pair{-1, 0}, std::pair{0, 1}, std::pair{0, -1}})
        if (x + dx >= 0 && x + dx < W && y + dy >= 0 && y + dy < H && std::fabs(truth.at(x, y) - truth.at(x + dx, y + dy)) > 0.5f) {
          steps.emplace_back(x, y);
          break;
        }
  ASSERT_FALSE(steps.empty());  // the test frame has strips at three Psi
  // Top-1 / +-1 of the discrete output on textured interior pixels (texture: metrics::texture_mask of
  // the all-in-focus frame, the leaderboard's definition).
  const Image tex = metrics::texture_mask(read_image(item / "aif.exr"));
  double se = 0, si = 0, ne = 0, nit = 0, it1 = 0, itw = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      bool near = false;
      for (const auto& [sx, sy] : steps) near = near || (std::abs(sx - x) <= 16 && std::abs(sy - y) <= 16);
      const double err = std::fabs(cont.psi.at(x, y) - truth.at(x, y));
      (near ? se : si) += err;
      ne += near;
      if (!near && tex.at(x, y) >= 0.5f) {
        const int dc = std::abs(cls(disc.psi.at(x, y)) - cls(truth.at(x, y)));
        ++nit, it1 += dc == 0, itw += dc <= 1;
      }
    }
  EXPECT_EQ(e.edge_pixels, std::size_t(ne));
  EXPECT_NEAR(e.mad_edge, se / ne, 1e-5);
  EXPECT_NEAR(e.mad_interior, si / (n - ne), 1e-5);
  ASSERT_GT(nit, 0);
  EXPECT_EQ(e.confusion_interior_textured.total(), std::size_t(nit));
  EXPECT_NEAR(e.confusion_interior_textured.top1(), it1 / nit, 1e-12);
  EXPECT_NEAR(e.confusion_interior_textured.within(1), itw / nit, 1e-12);
  // The frame's Psi is -4 / 3 / 10, the three class centres: the class-centre populations are the
  // whole frame and its textured interior (class_centre_mask itself is tested in metrics).
  EXPECT_EQ(e.confusion_class_centre.total(), e.pixels);
  EXPECT_NEAR(e.confusion_class_centre.top1(), top1 / n, 1e-12);
  EXPECT_EQ(e.confusion_class_centre_interior_textured.total(), std::size_t(nit));
  EXPECT_NEAR(e.confusion_class_centre_interior_textured.top1(), it1 / nit, 1e-12);
  EXPECT_EQ(e.confusion.total(), e.pixels);
  // The per-item record (for intervals over scenes) is this one item's MAD of the best output.
  ASSERT_EQ(e.items.size(), 1u);
  EXPECT_EQ(e.items[0].pixels, e.pixels);
  EXPECT_NEAR(e.items[0].mad, mad_c / n, 1e-5);
}

// The shipped models on a small held-out set (two 192x96 crops of rocket.jpg, a natural image in the
// test splits of configs/datasets/patches-fcn.json and patches-fcn180.json, with strips at Psi -4, 3,
// 10, imaged through each model's own camera), pinned to bands around the values measured with them
// (README "FCN depth"): a retrained model, or a change in the imaging or inference chain, shows here.
// (fixed-mask-180 reads this natural image worse than the 60-scene model, though it is better on the
// Kodak sweep, reports/fcn/kodak-sweep/; why is open: its set has 135 renders beside 6 photographs.)
TEST(FcnModel, ShippedModelsReadTheHeldOutStripsAsBefore) {
  const fs::path models = fs::path(PHASEBENCH_SOURCE_DIR) / "models" / "fcn";
  struct Pin {
    const char* name;
    double mad_discrete, mad_continuous, top1;
  };
  for (const Pin& pin : {Pin{"fixed-mask", PINNED_FIXED_MAD_D, PINNED_FIXED_MAD_C, PINNED_FIXED_TOP1},
                         Pin{"default", PINNED_LEARNED_MAD_D, PINNED_LEARNED_MAD_C, PINNED_LEARNED_TOP1},
                         Pin{"fixed-mask-180", PINNED_FIXED180_MAD_D, PINNED_FIXED180_MAD_C, PINNED_FIXED180_TOP1},
                         Pin{"learned60-mask-180", PINNED_LEARNED180_MAD_D, PINNED_LEARNED180_MAD_C, PINNED_LEARNED180_TOP1},
                         Pin{"fixed-ft-180", PINNED_FIXEDFT180_MAD_D, PINNED_FIXEDFT180_MAD_C, PINNED_FIXEDFT180_TOP1},
                         Pin{"learned60-ft-180", PINNED_LEARNEDFT180_MAD_D, PINNED_LEARNEDFT180_MAD_C, PINNED_LEARNEDFT180_TOP1},
                         Pin{"fixed-cls-180", PINNED_FIXEDCLS180_MAD_D, PINNED_FIXEDCLS180_MAD_C, PINNED_FIXEDCLS180_TOP1},
                         Pin{"learned60-cls-180", PINNED_LEARNEDCLS180_MAD_D, PINNED_LEARNEDCLS180_MAD_C, PINNED_LEARNEDCLS180_TOP1}}) {
    DepthModel m = load_model(models / pin.name);
    const fs::path set = small_images_set((models / pin.name / "camera.json").string(), "rocket.jpg");
    const FcnEvaluation e = evaluate_fcn(m, set, "all");
    std::printf("FCN %s: MAD discrete %.4f continuous %.4f top-1 %.4f\n", pin.name, e.mad_discrete, e.mad_continuous, e.confusion.top1());
    EXPECT_NEAR(e.mad_discrete, pin.mad_discrete, 0.03) << pin.name;
    EXPECT_NEAR(e.mad_continuous, pin.mad_continuous, 0.03) << pin.name;
    EXPECT_NEAR(e.confusion.top1(), pin.top1, 0.01) << pin.name;
  }
}

// LibTorch's first op sets OpenMP's thread count of the calling thread to its own default (1 on a
// 2-core VM); every OpenMP region after an FCN call, e.g. the next method in the harness, then ran on
// one core. Inference must leave the process at phasebench's thread count.
TEST(FcnModel, InferenceLeavesTheProcessAtPhasebenchsThreadCount) {
  set_thread_count(2);
  DepthModel m = load_model(fs::path(PHASEBENCH_SOURCE_DIR) / "models" / "fcn" / kDefaultModel);
  EXPECT_EQ(omp_get_max_threads(), 2) << "after loading";
  estimate_depth(m, Image(64, 48, 1, 0.4f), Output::Continuous);
  EXPECT_EQ(omp_get_max_threads(), 2) << "after inference";
  EXPECT_EQ(torch::get_num_threads(), 2);
  int team = 0;
#pragma omp parallel
  {
#pragma omp single
    team = omp_get_num_threads();
  }
  EXPECT_EQ(team, 2) << "a parallel region after the FCN";
}

// Without a "model" the continuous output reads kDefaultModel and the class map kDefaultDiscreteModel
// (trained with the class loss kept, its class map is the better one); a named model wins either way.
TEST(FcnModel, TheDefaultModelFollowsTheOutput) {
  methods::Registry r;
  register_fcn_methods(r);
  const auto model_of = [&r](const json& spec) { return r.make(spec, "test")->describe().at("model").get<std::string>(); };
  EXPECT_EQ(model_of({{"method", "fcn"}}), std::string("models/fcn/") + kDefaultModel);
  EXPECT_EQ(model_of({{"method", "fcn"}, {"output", "discrete"}}), std::string("models/fcn/") + kDefaultDiscreteModel);
  EXPECT_NE(std::string(kDefaultModel), kDefaultDiscreteModel);
  EXPECT_EQ(model_of({{"method", "fcn"}, {"output", "discrete"}, {"model", "fixed-ft-180"}}), "models/fcn/fixed-ft-180");
  EXPECT_EQ(model_of({{"method", "fcn"}, {"model", "fixed-cls-180"}}), "models/fcn/fixed-cls-180");
}

TEST(FcnModel, ExposureNormalisationIsTheClippedBoxMean) {
  // scores() divides by the running-sum box mean; compare with avg_pool (count_include_pad false).
  torch::manual_seed(8);
  DepthNet net(three_classes());
  net->eval();
  const torch::Tensor x = torch::rand({1, 1, 40, 37}) * 0.8 + 0.1;
  namespace F = torch::nn::functional;
  const torch::Tensor ref = F::avg_pool2d(x, F::AvgPool2dFuncOptions(31).stride(1).padding(15).count_include_pad(false));
  torch::NoGradGuard ng;
  const torch::Tensor a = net->head(net->body->forward(x / (ref + 0.02) - 1)), b = net->scores(x);
  EXPECT_LT((a - b).abs().max().item<double>(), 1e-4);
}

TEST(FcnModel, ExposureNormalisationInferencePathIsTheTrainingPathToTheByte) {
  // Inference runs a written-out loop, training the tensor operations (for gradients); the shipped
  // models were trained and validated through the latter, so the two must agree to the byte, on odd
  // sizes, frames narrower than the 31-px box and batches; and both must be the clipped box mean.
  torch::manual_seed(9);
  namespace F = torch::nn::functional;
  for (const auto& shape : std::vector<std::vector<std::int64_t>>{{1, 1, 40, 37}, {2, 1, 5, 3}, {1, 1, 1, 1}, {3, 1, 64, 96}, {1, 1, 17, 200}}) {
    const torch::Tensor x = torch::rand(shape) * 0.9 + 0.05;
    const torch::Tensor xg = x.clone().requires_grad_(true);
    const torch::Tensor train = exposure_normalised(xg);  // autograd path
    ASSERT_TRUE(train.requires_grad());
    torch::Tensor fast;
    {
      torch::NoGradGuard ng;
      fast = exposure_normalised(x);
    }
    EXPECT_TRUE(torch::equal(fast, train.detach())) << shape[2] << "x" << shape[3] << ": max difference "
                                                     << (fast - train.detach()).abs().max().item<double>();
    const torch::Tensor mean = F::avg_pool2d(x, F::AvgPool2dFuncOptions(31).stride(1).padding(15).count_include_pad(false));
    EXPECT_LT((fast - (x / (mean + 0.02) - 1)).abs().max().item<double>(), 1e-5) << shape[2] << "x" << shape[3];
  }
}

TEST(FcnModel, FoldedBatchNormGivesTheEvalScores) {
  // inference_scores folds each batch norm into its convolution; the truth is the unfolded network
  // in eval mode, on the shipped model (trained statistics) and on a fresh one whose statistics are
  // set far from identity (a fold that drops the mean, the variance or eps fails here).
  torch::manual_seed(12);
  DepthModel shipped = load_model(fs::path(PHASEBENCH_SOURCE_DIR) / "models" / "fcn" / "default");
  DepthNet fresh(three_classes());
  {
    torch::NoGradGuard ng;
    for (auto& b : fresh->named_buffers()) {
      if (b.key().find("running_mean") != std::string::npos) b.value().uniform_(-0.5, 0.5);
      if (b.key().find("running_var") != std::string::npos) b.value().uniform_(1e-4, 3.0);
    }
    for (auto& p : fresh->named_parameters())
      if (p.key().find(".1.") != std::string::npos || p.key().find(".4.") != std::string::npos) p.value().uniform_(-2, 2);
  }
  for (DepthNet* net : {&shipped.net, &fresh}) {
    (*net)->eval();
    const torch::Tensor x = torch::rand({1, 1, 80, 112}) * 0.8 + 0.1;
    torch::NoGradGuard ng;
    const torch::Tensor ref = (*net)->scores(x), got = (*net)->inference_scores(x);
    ASSERT_EQ(ref.sizes(), got.sizes());
    const double scale = ref.abs().max().item<double>();
    EXPECT_GT(scale, 1e-3);
    EXPECT_LT((ref - got).abs().max().item<double>(), 1e-5 * scale + 1e-6);
  }
}

TEST(FcnModel, UpsamplingIsAlignedWithTheScoreCells) {
  // A map that is linear in the cell index n becomes 16 n + 0.5 -> n at full resolution.
  const torch::Tensor cells = torch::arange(6, torch::kFloat32).reshape({1, 1, 1, 6}).expand({1, 1, 4, 6}).contiguous();
  const torch::Tensor up = upsample16(cells, 64, 96);
  for (int n = 1; n < 5; ++n) {
    const double at = 0.5 * (up[0][0][20][16 * n].item<double>() + up[0][0][20][16 * n + 1].item<double>());
    EXPECT_NEAR(at, n, 1e-5) << n;
  }
}

// Shift-and-stitch (estimate_depth's shifts = 2) against the training path written out here: the
// mean over the four offsets {0, 8}^2 of dense_probs (unfolded batch norm, tensor interpolation) of
// the reflected, moved frame, moved back; Psi the regression of that mean, the class its arg max.
TEST(FcnModel, ShiftAndStitchIsTheMeanOfFourMovedPasses) {
  torch::manual_seed(21);
  DepthNet net(three_classes());
  net->eval();
  DepthModel m{net, simulate::load_camera("thesis-kowa"), true, {}, {}, false};
  Image raw(80, 48, 1);
  Rng rng(5);
  for (float& v : raw.data) v = float(rng.uniform());
  namespace F = torch::nn::functional;
  torch::NoGradGuard ng;
  const torch::Tensor x = raw_tensor(raw);
  torch::Tensor sum = torch::zeros({1, 3, 48, 80});
  for (std::int64_t sy : {0, 8})
    for (std::int64_t sx : {0, 8}) {
      const torch::Tensor xs = F::pad(x, F::PadFuncOptions({sx, sx ? 16 - sx : 0, sy, sy ? 16 - sy : 0}).mode(torch::kReflect));
      sum += net->dense_probs(xs).slice(2, sy, sy + 48).slice(3, sx, sx + 80);
    }
  const torch::Tensor probs = sum / 4;
  const torch::Tensor ref_psi = net->regress(probs)[0][0];
  const DepthEstimate cont = estimate_depth(m, raw, Output::Continuous, 1, 2), disc = estimate_depth(m, raw, Output::Discrete, 1, 2);
  const torch::Tensor got = torch::from_blob(const_cast<float*>(cont.psi.data.data()), {48, 80}, torch::kFloat32);
  EXPECT_LT((got - ref_psi).abs().max().item<double>(), 1e-4);
  const auto top2 = std::get<0>(probs[0].topk(2, 0));
  const torch::Tensor cls = probs[0].argmax(0);
  const std::vector<double> cp = three_classes().class_psi;
  int differ = 0;
  for (int y = 0; y < 48; ++y)
    for (int x0 = 0; x0 < 80; ++x0)
      if ((top2[0][y][x0] - top2[1][y][x0]).item<float>() > 1e-5f && disc.psi.at(x0, y) != float(cp[std::size_t(cls[y][x0].item<std::int64_t>())])) ++differ;
  EXPECT_EQ(differ, 0);
  // Not the one-pass output (the test would pass for shifts ignored otherwise).
  const DepthEstimate one = estimate_depth(m, raw, Output::Continuous, 1, 1);
  double diff = 0;
  for (std::size_t i = 0; i < one.psi.data.size(); ++i) diff = std::max(diff, double(std::fabs(one.psi.data[i] - cont.psi.data[i])));
  EXPECT_GT(diff, 1e-3);
  // A frame under two cells falls back to one pass; other shift counts are refused.
  Image tiny(20, 12, 1);
  for (float& v : tiny.data) v = float(rng.uniform());
  EXPECT_EQ(estimate_depth(m, tiny, Output::Continuous, 1, 2).psi.data, estimate_depth(m, tiny, Output::Continuous, 1, 1).psi.data);
  EXPECT_THROW(estimate_depth(m, raw, Output::Continuous, 1, 3), UsageError);
}

TEST(FcnModel, InferenceUpsamplingAndFusedArgMaxAreTheTensorVersions) {
  // The inference interpolation, and the discrete output's fused interpolation + arg max, against
  // the tensor version: upsample16 of every class map, then max over the classes. Random softmax maps of odd sizes (also 1x1 and one
  // row), H, W not multiples of 16 of the map; the class must agree wherever the reference's best
  // two differ by more than rounding, the value everywhere.
  torch::manual_seed(13);
  for (const auto& [C, h, w] : std::vector<std::tuple<int, int, int>>{{15, 5, 7}, {3, 1, 1}, {15, 1, 9}, {4, 12, 3}}) {
    const torch::Tensor low = torch::softmax(3 * torch::randn({1, C, h, w}), 1);
    for (const auto& [H, W] : std::vector<std::pair<std::int64_t, std::int64_t>>{{16 * h, 16 * w}, {16 * h - 5, 16 * w - 11}}) {
      if (H < 1 || W < 1) continue;
      const torch::Tensor up = upsample16(low, H, W)[0];  // [C, H, W]
      EXPECT_LT((upsample16_inference(low, H, W) - up).abs().max().item<double>(), 1e-6) << C << " " << h << "x" << w;
      const auto [ref_value, ref_class] = up.max(0);
      const auto [cls, value] = upsampled_arg_max(low, H, W);
      ASSERT_EQ(cls.sizes(), ref_class.sizes());
      EXPECT_LT((value - ref_value).abs().max().item<double>(), 1e-6) << C << " " << h << "x" << w;
      const torch::Tensor top2 = std::get<0>(up.topk(std::min(2, C), 0));
      const torch::Tensor margin = C > 1 ? top2[0] - top2[1] : torch::ones({H, W});
      const torch::Tensor differ = (cls != ref_class) & (margin > 1e-6);
      EXPECT_EQ(differ.sum().item<std::int64_t>(), 0) << C << " " << h << "x" << w << " -> " << H << "x" << W;
    }
  }
}

TEST(FcnModel, SaveLoadRoundTripAndCorruptWeights) {
  const fs::path w = temp_dir("model");
  torch::manual_seed(4);
  DepthModel m{DepthNet(three_classes()), simulate::load_camera("thesis-kowa"), false, {{"note", "test"}}, {}, false};
  save_model(m, w);
  DepthModel l = load_model(w);
  const auto a = m.net->parameters(), b = l.net->parameters();
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_TRUE(torch::equal(a[i], b[i]));
  EXPECT_EQ(l.camera.mask.radii, m.camera.mask.radii);
  EXPECT_THROW(estimate_depth(l, Image(32, 32, 1, 0.5f), Output::Continuous), UsageError);  // no trained head
  {
    std::fstream f(w / "model.pt", std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(100);
    f.put('\x7f');
  }
  EXPECT_THROW(load_model(w), UsageError);
  EXPECT_THROW(load_model(w / "missing"), UsageError);
  fs::remove_all(w);
}

TEST(FcnModel, HardInputsGiveFiniteBoundedOutput) {
  torch::manual_seed(5);
  DepthModel m{DepthNet(three_classes()), simulate::load_camera("thesis-kowa"), true, {}, {}, false};
  {
    torch::NoGradGuard ng;
    m.net->regress->weight.fill_(100.0f);  // an extreme head: the output must still stay bounded
  }
  Rng rng(1);
  std::vector<Image> inputs = {Image(1, 1, 1, 0.5f), Image(3, 5, 1, 0.2f), Image(17, 33, 1, 0.f), Image(40, 24, 1, 1.f),
                               Image(1920 / 8, 1080 / 8, 1, 0.f)};
  for (auto& v : inputs.back().data) v = float(rng.uniform());
  Image nan(20, 20, 1, 0.3f);
  nan.data[5] = std::numeric_limits<float>::quiet_NaN();
  nan.data[7] = std::numeric_limits<float>::infinity();
  inputs.push_back(nan);
  for (const Image& in : inputs)
    for (Output o : {Output::Discrete, Output::Continuous}) {
      const DepthEstimate e = estimate_depth(m, in, o);
      ASSERT_EQ(e.psi.width, in.width);
      ASSERT_EQ(e.psi.height, in.height);
      for (float v : e.psi.data) {
        ASSERT_TRUE(std::isfinite(v));
        ASSERT_GE(v, -4.5f);
        ASSERT_LE(v, 10.5f);
      }
      for (float v : e.confidence.data) ASSERT_TRUE(v >= 0 && v <= 1);
    }
  EXPECT_THROW(estimate_depth(m, Image(4, 4, {"R", "G", "B"}), Output::Discrete), UsageError);
}

TEST(FcnSpec, BadFieldsAreNamed) {
  json ok = {{"name", "x"}, {"patches", {{"dir", "p"}}}, {"fcn_stages", false}};
  EXPECT_NO_THROW(parse_fcn_train_spec(ok));
  auto msg = [&](json j) {
    try {
      parse_fcn_train_spec(j);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  json a = ok;
  a["optics"] = {{"kernel_px", 64}};
  EXPECT_NE(msg(a).find("optics.kernel_px"), std::string::npos);
  json b = ok;
  b["network"] = {{"widths", {8, 8}}};
  EXPECT_NE(msg(b).find("network.widths"), std::string::npos);
  json c = ok;
  c["fcn_stages"] = true;
  EXPECT_NE(msg(c).find("images_spec"), std::string::npos);
  json d = ok;
  d["classifer"] = json::object();
  EXPECT_NE(msg(d).find("classifer"), std::string::npos);
  json e = ok;
  e["fcn"] = {{"targets", "soft"}};
  EXPECT_NE(msg(e).find("fcn.targets"), std::string::npos);
  json f = ok;
  f["continuous"] = {{"class_loss_weight", -1}};
  EXPECT_NE(msg(f).find("continuous.class_loss_weight"), std::string::npos);
  f["continuous"] = {{"class_loss_weight", 0.5}};
  EXPECT_DOUBLE_EQ(parse_fcn_train_spec(f).continuous.class_loss_weight, 0.5);
}


// class_prior round trip: saved with the model, recorded into an existing model.json (model.pt
// untouched), and refused by the same rule on write and on read (length, NaN, negative, sum).
TEST(FcnModel, ClassPriorIsRecordedAndCheckedOnWriteAndRead) {
  const fs::path w = temp_dir("prior");
  torch::manual_seed(4);
  DepthModel m{DepthNet(three_classes()), simulate::load_camera("thesis-kowa"), false, {}, {0.5, 0.3, 0.2}, false};
  save_model(m, w);
  EXPECT_EQ(load_model(w).class_prior, (std::vector<double>{0.5, 0.3, 0.2}));
  const std::string weights = sha256_file(w / "model.pt");
  record_class_prior(w, {0.2, 0.2, 0.6}, {{"images_set", "test"}});
  EXPECT_EQ(load_model(w).class_prior, (std::vector<double>{0.2, 0.2, 0.6}));
  EXPECT_EQ(sha256_file(w / "model.pt"), weights);
  for (const std::vector<double>& bad : {std::vector<double>{0.5, 0.5}, {0.5, 0.6, -0.1}, {0.5, 0.3, 0.3}, {std::nan(""), 0.5, 0.5}})
    EXPECT_THROW(record_class_prior(w, bad, json::object()), UsageError);
  json j = load_json_file((w / "model.json").string());
  for (const json& bad : {json{0.2, 0.2}, json{0.2, -0.2, 1.0}, json{0.2, "x", 0.8}, json("flat")}) {
    j["class_prior"] = bad;
    std::ofstream(w / "model.json") << j.dump();
    EXPECT_THROW(load_model(w), UsageError) << bad.dump();
  }
  fs::remove_all(w);
}

// A flat Psi prior (DepthModel::flat_prior) against the training path written out: softmax of the
// eval-mode scores minus log class_prior, interpolated, its arg max (discrete) or regression
// (continuous). A uniform class_prior changes nothing; a skewed one moves some pixels' class; a
// model without class_prior is refused.
TEST(FcnModel, FlatPriorDividesTheClassProbabilitiesByTheTrainingPrior) {
  torch::manual_seed(23);
  DepthNet net(three_classes());
  net->eval();
  DepthModel m{net, simulate::load_camera("thesis-kowa"), true, {}, {0.8, 0.15, 0.05}, true};
  Image raw(80, 48, 1);
  Rng rng(7);
  for (float& v : raw.data) v = float(rng.uniform());
  torch::NoGradGuard ng;
  const torch::Tensor x = raw_tensor(raw);
  const torch::Tensor log_prior = torch::tensor(std::vector<double>{0.8, 0.15, 0.05}).log().to(torch::kFloat32).view({1, 3, 1, 1});
  const torch::Tensor low = torch::softmax(net->scores(x) - log_prior, 1);
  const torch::Tensor cls = upsample16(low, 48, 80)[0].argmax(0);
  const torch::Tensor ref_psi = upsample16(net->regress(low), 48, 80)[0][0].clamp(-4.5, 10.5);
  const DepthEstimate disc = estimate_depth(m, raw, Output::Discrete, 1), cont = estimate_depth(m, raw, Output::Continuous, 1);
  const auto& cp = net->spec().class_psi;
  int mismatched = 0;
  for (int y = 0; y < 48; ++y)
    for (int xx = 0; xx < 80; ++xx) mismatched += disc.psi.at(xx, y) != float(cp[std::size_t(cls[y][xx].item<std::int64_t>())]);
  EXPECT_LE(mismatched, 2);  // ties of the interpolation only
  const torch::Tensor got = torch::from_blob(const_cast<float*>(cont.psi.data.data()), {48, 80}, torch::kFloat32);
  EXPECT_LT((got - ref_psi).abs().max().item<double>(), 1e-4);
  // The skewed prior moves classes; a uniform one is the training output exactly.
  m.flat_prior = false;
  const DepthEstimate plain = estimate_depth(m, raw, Output::Discrete, 1);
  int moved = 0;
  for (std::size_t i = 0; i < plain.psi.data.size(); ++i) moved += plain.psi.data[i] != disc.psi.data[i];
  EXPECT_GT(moved, 0);
  m.flat_prior = true;
  m.class_prior = {1.0 / 3, 1.0 / 3, 1.0 / 3};
  const DepthEstimate uniform = estimate_depth(m, raw, Output::Discrete, 1);
  int changed = 0;
  for (std::size_t i = 0; i < plain.psi.data.size(); ++i) changed += plain.psi.data[i] != uniform.psi.data[i];
  EXPECT_LE(changed, 2);  // a constant shift of the scores: rounding at ties only
  m.class_prior.clear();
  EXPECT_THROW(estimate_depth(m, raw, Output::Discrete, 1), UsageError);
}

// The recorded prior is the share of each class in the items' Psi histograms, by the targets' rule
// (nearest class centre, ties to even, clamped to the end classes), over the named split only.
TEST(FcnRecipe, ClassPriorCountsTheSplitsHistogramsByNearestClass) {
  const fs::path dir = fs::temp_directory_path() / "phasebench-class-prior";
  fs::remove_all(dir);
  const auto item = [&](const std::string& id, const json& hist) {
    fs::create_directories(dir / "items" / id);
    std::ofstream(dir / "items" / id / "meta.json") << json{{"psi", {{"histogram", hist}}}}.dump();
  };
  item("a", json::array({{{"psi", -1.2}, {"pixels", 3}}, {{"psi", -0.5}, {"pixels", 2}}, {{"psi", 0.4}, {"pixels", 1}},
                         {{"psi", 0.7}, {"pixels", 7}}}));
  item("b", json::array({{{"psi", 1.5}, {"pixels", 4}}, {{"psi", 3.0}, {"pixels", 10}}}));  // 3.0: beyond the last class
  item("c", json::array({{{"psi", 0.0}, {"pixels", 1000}}}));                              // the other split
  std::ofstream(dir / "manifest.json") << json{{"splits", {{"train", {"a", "b"}}, {"test", {"c"}}}}}.dump();
  // Classes -1, 0, 1: -1.2 -> -1; -0.5 -> -1 (tie, to even: index 0); 0.4 -> 0; 0.7 -> 1 (nearest, not
  // the class below); 1.5 -> 1 (tie, index 2); 3.0 -> 1.
  const std::vector<double> p = class_prior_of_set(dir, "train", {-1, 0, 1});
  ASSERT_EQ(p.size(), 3u);
  EXPECT_NEAR(p[0], 5.0 / 27, 1e-12);
  EXPECT_NEAR(p[1], 1.0 / 27, 1e-12);
  EXPECT_NEAR(p[2], 21.0 / 27, 1e-12);
  EXPECT_THROW(class_prior_of_set(dir, "validation", {-1, 0, 1}), UsageError);
  fs::remove_all(dir);
}

// The recipe's images set is named by content: the same images spec through the same camera is the
// same folder whichever model asks (no identical 14-min sets per model name), and another mask or
// another images spec is another folder (a stale set is never reused).
TEST(FcnRecipe, ImagesSetIsNamedByCameraAndSpecContent) {
  const fs::path root = fs::temp_directory_path() / "phasebench-images-location";
  const fs::path src = fs::path(PHASEBENCH_SOURCE_DIR) / "configs" / "datasets";
  const simulate::CameraConfig cam = simulate::load_camera("thesis-kowa");
  const ImagesSetLocation a = images_set_location(src / "render-fcn180.json", cam, root);
  const ImagesSetLocation b = images_set_location(src / "render-fcn180.json", simulate::load_camera("thesis-kowa"), root);
  EXPECT_EQ(a.dir, b.dir);
  EXPECT_EQ(a.camera_file, b.camera_file);
  EXPECT_EQ(a.dir.parent_path(), root);
  EXPECT_EQ(a.spec.at("camera").get<std::string>(), a.camera_file.string());
  simulate::CameraConfig other = cam;
  other.mask.phases_rad[0] += 1e-6;  // a learned mask one step away
  const ImagesSetLocation c = images_set_location(src / "render-fcn180.json", other, root);
  EXPECT_NE(c.dir, a.dir);
  EXPECT_NE(c.camera_file, a.camera_file);
  const ImagesSetLocation d = images_set_location(src / "render-fcn.json", cam, root);
  EXPECT_NE(d.dir, a.dir);
  EXPECT_EQ(d.camera_file, a.camera_file);  // one camera file per camera
}

}  // namespace
}  // namespace phasebench::fcn
