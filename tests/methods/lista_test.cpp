// LISTA: the unrolled network against plain ISTA, the training graph against inference, the
// fixed-point emulation against int64 arithmetic and against float, restoration on hard and
// odd-sized images, training that lowers the validation loss, model files.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "phasebench/core/error.h"
#include "phasebench/core/image_io.h"
#include "phasebench/core/parallel.h"
#include "phasebench/core/rng.h"
#include "phasebench/methods/lista/fixed_point.h"
#include "phasebench/methods/lista/restore.h"
#include "phasebench/methods/lista/train.h"
#include "phasebench/methods/sparse/patches.h"
#include "phasebench/metrics/image_metrics.h"
#include "phasebench/simulate/capture.h"
#include "phasebench/simulate/sensor.h"

namespace phasebench::lista {
namespace {
namespace fs = std::filesystem;
using simulate::Cfa;

const fs::path kShared = PHASEBENCH_SHARED_DATA;
const fs::path kModels = fs::path(PHASEBENCH_SOURCE_DIR) / "models";

const simulate::Optics& kowa() {
  static const simulate::Optics o(simulate::load_camera("thesis-kowa"));
  return o;
}

// A small multi-focus dictionary (zero-context blur: no training images needed), 48 atoms per Psi.
const sparse::MultiFocusDictionary& small_dictionary(std::vector<double> psis) {
  static std::map<std::vector<double>, std::unique_ptr<sparse::MultiFocusDictionary>> cache;
  auto& slot = cache[psis];
  if (!slot) {
    sparse::Dictionary d = sparse::load_dictionary(kModels / "sparse" / "natural-192");
    d.atoms.conservativeResize(Eigen::NoChange, 48);
    sparse::MultiFocusOptions mo;
    mo.psis = psis;
    slot = std::make_unique<sparse::MultiFocusDictionary>(d, kowa(), mo);
  }
  return *slot;
}

// A capture of a Kodak crop at one Psi (thesis-kowa, AWGN 3 DN).
simulate::Capture capture(const std::string& file, int x0, int y0, int w, int h, double psi, std::uint64_t seed) {
  static simulate::PsfCache psfs(kowa());
  const Image aif = crop(read_linear_rgb(kShared / "kodak" / file), x0, y0, w, h);
  return simulate::simulate_capture(aif, simulate::constant_psi_map(kowa().config(), w, h, psi), psfs, kowa().config().sensor, {}, seed);
}

Eigen::MatrixXf some_patches(const Image& raw, int stride) {
  const Image padded = pad_mosaic(raw, 8);
  return raw_patches(padded, Cfa::RGGB, sparse::patch_grid(padded.width, padded.height, 8, stride), 8).y;
}

// --- the unrolled network is T iterations of ISTA ---
TEST(Lista, UntrainedNetworkIsExactlyTIterationsOfIsta) {
  const auto& mf = small_dictionary({0, 4, 8});
  const IstaDictionary d = ista_dictionary(mf, -1, 0.005);
  EXPECT_EQ(d.q.cols(), mf.joint(0).omp->atoms());
  // L is the largest eigenvalue of Q^T Q: the power method agrees.
  Eigen::VectorXd v = Eigen::VectorXd::Ones(d.q.cols());
  for (int i = 0; i < 500; ++i) v = (d.q.transpose() * (d.q * v)).normalized();
  EXPECT_NEAR((d.q * v).squaredNorm(), d.lipschitz, 1e-6 * d.lipschitz);
  const auto cap = capture("kodim05.png", 100, 100, 96, 64, 4, 1);
  const Eigen::MatrixXf y = some_patches(cap.raw, 4);
  for (int t : {1, 2, 4, 8}) {
    const Network net = network_from_ista(d, t, Output::Rgb);
    const Eigen::MatrixXd ref = ista_codes(d, y.cast<double>(), t);
    const double scale = std::max(1e-12, ref.cwiseAbs().maxCoeff());
    EXPECT_LE((lista_codes(net, y).cast<double>() - ref).cwiseAbs().maxCoeff(), 1e-5 * std::max(1.0, scale)) << "T " << t;
    // The training graph (LibTorch) computes the same network.
    EXPECT_LE((torch_codes(net, y).cast<double>() - ref).cwiseAbs().maxCoeff(), 1e-5 * std::max(1.0, scale)) << "T " << t;
    EXPECT_LE((torch_forward(net, y) - lista_forward(net, y)).cwiseAbs().maxCoeff(), 1e-5) << "T " << t;
    // Non-trivial: ISTA with more iterations uses more atoms.
    if (t == 8) {
      EXPECT_GT((ref.array().abs() > 0).count(), y.cols());
    }
  }
}

TEST(Lista, SoftThresholdMatchesItsDefinition) {
  for (float t : {0.0f, 0.1f, 2.0f})
    for (float x : {-3.0f, -2.0f, -0.05f, 0.0f, 0.05f, 1.9f, 2.5f}) {
      const float ref = x > t ? x - t : (x < -t ? x + t : 0.0f);
      EXPECT_FLOAT_EQ(soft(x, t), ref) << x << " " << t;
    }
}

TEST(Lista, YCbCr422RoundTripAndLuma) {
  const Eigen::MatrixXd a = rgb_to_ycbcr422(8), b = ycbcr422_to_rgb(8);
  // A patch whose chroma is constant over each horizontal pixel pair survives the round trip.
  Rng rng(2);
  Eigen::VectorXd rgb(192);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; x += 2) {
      const double grey = rng.uniform(), cr = 0.2 * rng.uniform(), cb = 0.2 * rng.uniform();
      for (int dx = 0; dx < 2; ++dx) {
        const double l = grey + 0.1 * rng.uniform() * dx;  // luma may differ inside a pair
        rgb(0 * 64 + y * 8 + x + dx) = l + cr;
        rgb(1 * 64 + y * 8 + x + dx) = l;
        rgb(2 * 64 + y * 8 + x + dx) = l + cb;
      }
    }
  // R - Y and B - Y constant over each pair: the chroma is too (the chroma rows sum to zero).
  EXPECT_LE((b * (a * rgb) - rgb).cwiseAbs().maxCoeff(), 1e-5);
  Eigen::VectorXd grey(192);
  for (int i = 0; i < 64; ++i) grey(i) = grey(64 + i) = grey(128 + i) = 0.01 * i;
  EXPECT_LE((a * grey).segment(64, 64).cwiseAbs().maxCoeff(), 1e-5);  // no chroma in grey
  // Luma is the BT.601 weighting, chroma the mean of the pair.
  const Eigen::VectorXd ycc = a * rgb;
  EXPECT_NEAR(ycc(0), 0.299 * rgb(0) + 0.587 * rgb(64) + 0.114 * rgb(128), 1e-12);
  EXPECT_NEAR(ycc(64), 0.5 * (-0.168736 * (rgb(0) + rgb(1)) - 0.331264 * (rgb(64) + rgb(65)) + 0.5 * (rgb(128) + rgb(129))), 1e-12);
}

// --- fixed point ---
TEST(FixedPoint, DoubleGemmEmulationEqualsInt64ArithmeticBitForBit) {
  const Network net = network_from_ista(ista_dictionary(small_dictionary({8}), -1, 0.01), 4, Output::Rgb);
  const auto cap = capture("kodim07.png", 200, 150, 64, 48, 8, 3);
  const Eigen::MatrixXf y = some_patches(cap.raw, 2);
  const FixedPointNetwork q(net, y);
  const Eigen::MatrixXf a = q.forward(y), b = q.forward_reference(y);
  ASSERT_EQ(a.rows(), b.rows());
  EXPECT_EQ((a - b).cwiseAbs().maxCoeff(), 0.0f);
  // And it approximates float closely (16-bit data: relative error ~1e-3 of the range).
  const Eigen::MatrixXf f = lista_forward(net, y);
  EXPECT_LE((a - f).cwiseAbs().maxCoeff(), 2e-3 * f.cwiseAbs().maxCoeff());
  EXPECT_EQ(q.describe()["data_bits"], 16);
  // Out-of-range inputs saturate instead of wrapping.
  const Eigen::MatrixXf big = y * 50.0f;
  EXPECT_TRUE(q.forward(big).allFinite());
  EXPECT_GT(q.saturations(), 0);
  EXPECT_THROW(FixedPointNetwork(net, y, {16, 20}), UsageError);  // accumulator narrower than a product
}

TEST(FixedPoint, RestoreStaysWithinATenthOfADecibelOfFloat) {
  const Network net = network_from_ista(ista_dictionary(small_dictionary({8}), -1, 0.01), 8, Output::Rgb);
  const auto cap = capture("kodim03.png", 100, 100, 160, 128, 8, 4);
  const FixedPointNetwork q(net, calibration_patches(cap.raw, 8, Cfa::RGGB));
  const Image f = restore_lista(cap.raw, net, Cfa::RGGB, {});
  const Image x = restore_lista(cap.raw, net, Cfa::RGGB, {}, nullptr, [&](const Eigen::MatrixXf& y) { return q.forward(y); });
  const Image ref = linear_to_srgb(cap.aif);
  const double pf = metrics::psnr(ref, linear_to_srgb(f), 1), px = metrics::psnr(ref, linear_to_srgb(x), 1);
  EXPECT_LE(std::abs(pf - px), 0.1) << pf << " vs " << px;
}

// --- restore ---
TEST(ListaRestore, PadMosaicKeepsEveryPixelsCfaColour) {
  Image raw(5, 3, 1);
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 5; ++x) raw.at(x, y) = float(10 * y + x);
  const Image p = pad_mosaic(raw, 8);
  EXPECT_EQ(p.width, 8);
  EXPECT_EQ(p.height, 8);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) {
      const float v = p.at(x, y);
      const int sx = int(v) % 10, sy = int(v) / 10;
      EXPECT_EQ(sx % 2, x % 2) << x << "," << y;  // same CFA site parity, so the same colour
      EXPECT_EQ(sy % 2, y % 2) << x << "," << y;
      if (x < 5 && y < 3) {
        EXPECT_EQ(v, raw.at(x, y));
      }
    }
  EXPECT_THROW(pad_mosaic(Image(1, 9, 1), 8), UsageError);
}

TEST(ListaRestore, HardAndOddSizedImagesGiveFiniteImagesOfTheirSize) {
  const Network net = network_from_ista(ista_dictionary(small_dictionary({8}), -1, 0.01), 4, Output::YCbCr422);
  for (auto [w, h] : {std::pair{8, 8}, {9, 13}, {3, 2}, {31, 17}}) {
    Image raw(w, h, 1, 0.5f);
    const Image out = restore_lista(raw, net, Cfa::RGGB, {});
    ASSERT_EQ(out.width, w);
    ASSERT_EQ(out.height, h);
    for (float v : out.data) ASSERT_TRUE(std::isfinite(v));
    // A flat raw is a flat grey scene: the DC carries it, the network adds nothing.
    for (float v : out.data) EXPECT_NEAR(v, 0.5f, 1e-6f);
  }
  Image sat(40, 24, 1, 1.0f), zero(40, 24, 1, 0.0f);
  for (const Image* r : {&sat, &zero})
    for (float v : restore_lista(*r, net, Cfa::RGGB, {}).data) ASSERT_TRUE(v >= 0 && v <= 1);
  Image nan(16, 16, 1, 0.5f);
  nan.at(3, 3) = std::nanf("");
  EXPECT_THROW(restore_lista(nan, net, Cfa::RGGB, {}), UsageError);
  RestoreOptions odd;
  odd.stride = 3;
  EXPECT_THROW(restore_lista(sat, net, Cfa::RGGB, odd), UsageError);
}

// The aggregation window changes only how overlapping patches are averaged: a flat raw stays flat,
// window 0 is the plain average bit for bit, and a window moves a textured image's output.
TEST(ListaRestore, WindowedAggregation) {
  const Network net = network_from_ista(ista_dictionary(small_dictionary({8}), -1, 0.01), 4, Output::Rgb);
  RestoreOptions win;
  win.window_sigma_px = 2.0;
  Image flat(24, 16, 1, 0.5f);
  for (float v : restore_lista(flat, net, Cfa::RGGB, win).data) EXPECT_NEAR(v, 0.5f, 1e-6f);
  const auto cap = capture("kodim09.png", 0, 0, 64, 48, 8, 5);
  RestoreOptions zero;
  zero.window_sigma_px = 0;
  EXPECT_EQ(restore_lista(cap.raw, net, Cfa::RGGB, zero).data, restore_lista(cap.raw, net, Cfa::RGGB, {}).data);
  EXPECT_NE(restore_lista(cap.raw, net, Cfa::RGGB, win).data, restore_lista(cap.raw, net, Cfa::RGGB, {}).data);
}

TEST(ListaRestore, SameBytesAtOneAndTwoThreads) {
  const Network net = network_from_ista(ista_dictionary(small_dictionary({8}), -1, 0.01), 4, Output::Rgb);
  const auto cap = capture("kodim09.png", 0, 0, 200, 150, 8, 5);
  RestoreOptions ro;
  ro.chunk = 500;  // many chunks per thread
  set_thread_count(1);
  const Image a = restore_lista(cap.raw, net, Cfa::RGGB, ro);
  set_thread_count(2);
  const Image b = restore_lista(cap.raw, net, Cfa::RGGB, ro);
  set_thread_count(0);
  EXPECT_EQ(a.data, b.data);
}

// --- training ---
TEST(ListaTraining, LowersTheValidationLossAndIsDeterministic) {
  const Network init = network_from_ista(ista_dictionary(small_dictionary({8}), -1, 0.01), 3, Output::Rgb);
  PairOptions po;
  po.stride = 2;
  po.max_per_item = 3000;
  // Train on the top of two images, validate on their bottoms (held-out pixels, similar content).
  TrainingPairs train, val;
  for (const char* f : {"kodim01.png", "kodim08.png"}) {
    const auto top = capture(f, 0, 0, 512, 200, 8, 6), bottom = capture(f, 0, 300, 512, 200, 8, 7);
    append_pairs(train, pairs_from_capture(top.raw, top.aif, Cfa::RGGB, po));
    append_pairs(val, pairs_from_capture(bottom.raw, bottom.aif, Cfa::RGGB, po));
  }
  ASSERT_EQ(train.size(), 6000u);
  TrainOptions to;
  to.epochs = 3;
  to.batch = 64;
  to.learning_rate = 1e-3;
  to.progress = false;
  TrainReport r1, r2;
  const Network a = train_network(init, train, val, to, &r1);
  ASSERT_EQ(r1.val_loss.size(), 4u);
  EXPECT_NEAR(r1.val_loss.front(), mean_loss(init, val), 1e-9);
  EXPECT_LT(r1.val_loss.back(), 0.8 * r1.val_loss.front()) << r1.val_loss.front() << " -> " << r1.val_loss.back();
  for (const auto& t : a.theta) EXPECT_GE(t.minCoeff(), 0.0f);
  const Network b = train_network(init, train, val, to, &r2);
  EXPECT_EQ(r1.val_loss, r2.val_loss);
  EXPECT_EQ((a.s[0] - b.s[0]).cwiseAbs().maxCoeff(), 0.0f);
}

TEST(ListaTraining, ResumesFromItsCheckpoint) {
  const fs::path dir = fs::temp_directory_path() / "phasebench_lista_ckpt";
  fs::remove_all(dir);
  const Network init = network_from_ista(ista_dictionary(small_dictionary({8}), -1, 0.01), 2, Output::Rgb);
  PairOptions po;
  po.max_per_item = 1500;
  const auto tr = capture("kodim04.png", 0, 0, 200, 200, 8, 8);
  const TrainingPairs train = pairs_from_capture(tr.raw, tr.aif, Cfa::RGGB, po);
  TrainOptions to;
  to.epochs = 2;
  to.batch = 64;
  to.progress = false;
  to.checkpoint = dir / "c.pt";
  to.checkpoint_key = "k";
  TrainReport full, first, rest;
  TrainOptions plain = to;
  plain.checkpoint.clear();
  const Network whole = train_network(init, train, {}, plain, &full);
  TrainOptions one = to;
  one.epochs = 1;
  train_network(init, train, {}, one, &first);  // "killed" after epoch 1
  const Network resumed = train_network(init, train, {}, to, &rest);
  EXPECT_EQ(rest.resumed_from_epoch, 1);
  EXPECT_EQ(rest.train_loss.size(), 2u);
  EXPECT_NEAR(rest.val_loss.back(), full.val_loss.back(), 1e-9 + 1e-6 * full.val_loss.back());
  EXPECT_LE((resumed.w - whole.w).cwiseAbs().maxCoeff(), 1e-6f);
  fs::remove_all(dir);
}

// --- transposed pairs are the pairs of the transposed scene (radially symmetric optics, RGGB) ---
TEST(ListaTraining, TransposedPairsArePairsOfTheTransposedScene) {
  static simulate::PsfCache psfs(kowa());
  simulate::Sensor quiet = kowa().config().sensor;
  quiet.noise.awgn_sigma_dn = 0;  // noise-free: the two captures must agree pixel for pixel
  const int n = 96;
  const Image aif = crop(read_linear_rgb(kShared / "kodak" / "kodim13.png"), 300, 200, n, n);
  Image aif_t(n, n, 3);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x)
      for (int c = 0; c < 3; ++c) aif_t.at(x, y, c) = aif.at(y, x, c);
  const auto map = simulate::constant_psi_map(kowa().config(), n, n, 8);
  const auto a = simulate::simulate_capture(aif, map, psfs, quiet, {}, 1), b = simulate::simulate_capture(aif_t, map, psfs, quiet, {}, 1);
  PairOptions po;
  po.stride = 4;
  po.max_per_item = 0;  // every origin, in row-major order
  po.srgb_weight = true;
  const TrainingPairs pa = pairs_from_capture(a.raw, a.aif, Cfa::RGGB, po), pb = pairs_from_capture(b.raw, b.aif, Cfa::RGGB, po);
  const TrainingPairs ta = transposed_pairs(pa, 8);
  const int per_row = (n - 8) / 4 + 1;
  ASSERT_EQ(pa.size(), std::size_t(per_row * per_row));
  double worst_y = 0, worst_t = 0, worst_w = 0;
  std::size_t rounding_flips = 0;
  for (int i = 0; i < per_row; ++i)
    for (int j = 0; j < per_row; ++j) {
      const Eigen::Index k = i * per_row + j, kt = j * per_row + i;  // origin (x, y) -> (y, x)
      const Eigen::VectorXf dy = (ta.y.col(k) - pb.y.col(kt)).cwiseAbs();
      rounding_flips += std::size_t((dy.array() > 1e-4f).count());  // 8-bit rounding may flip on a float tie
      worst_y = std::max(worst_y, double(dy.maxCoeff()));
      worst_t = std::max(worst_t, double((ta.target.col(k) - pb.target.col(kt)).cwiseAbs().maxCoeff()));
      worst_w = std::max(worst_w, double((ta.weight.col(k) - pb.weight.col(kt)).cwiseAbs().maxCoeff()));
    }
  EXPECT_LT(worst_y, 1.01 / 255) << "raw patches of the transposed scene";
  EXPECT_LE(rounding_flips, pa.y.size() / 1000);
  EXPECT_LT(worst_t, 2e-3) << "sharp targets (minus the raw DC) of the transposed scene";
  EXPECT_LT(worst_w, 1e-3);
  // Transposing twice is the identity; the spec refuses cameras whose PSFs are not symmetric.
  EXPECT_EQ((transposed_pairs(ta, 8).target - pa.target).cwiseAbs().maxCoeff(), 0.0f);
  nlohmann::json j = {{"name", "t"}, {"datasets", {{{"dir", "d"}}}}, {"pairs", {{"transpose", true}}}};
  EXPECT_TRUE(parse_lista_train_spec(j).pairs.transpose);
  EXPECT_EQ(parse_lista_train_spec(j).resolved.at("pairs").at("transpose"), true);
  j["output"] = "ycbcr422";
  EXPECT_THROW(parse_lista_train_spec(j), UsageError);
  // Aberrations: defocus (Table 1 index 3) and spherical (8) keep the pupil symmetric; astigmatism (4) does not.
  const fs::path cam = fs::temp_directory_path() / "phasebench_lista_transpose_camera.json";
  j["output"] = "rgb";
  j["camera"] = cam.string();
  for (const auto& [index, allowed] : std::vector<std::pair<std::string, bool>>{{"3", true}, {"8", true}, {"4", false}, {"6", false}}) {
    nlohmann::json c = kowa().config().to_json();
    c["aberrations"] = {{"zernike_rad", {{index, 0.5}}}};
    std::ofstream(cam) << c.dump();
    if (allowed)
      EXPECT_NO_THROW(parse_lista_train_spec(j)) << "Zernike " << index;
    else
      EXPECT_THROW(parse_lista_train_spec(j), UsageError) << "Zernike " << index;
  }
  fs::remove(cam);
}

// --- a deeper network can start where a trained shallower one ended (spec "init_from") ---
TEST(ListaTraining, WarmStartDeepensTheTrainedNetwork) {
  Network net = network_from_ista(ista_dictionary(small_dictionary({8}), -1, 0.01), 3, Output::Rgb);
  Rng rng(3);  // distinct layers, so a repeat of the wrong one shows
  for (auto& m : net.s) m = m.unaryExpr([&](float v) { return v + float(0.01 * rng.normal()); });
  for (auto& t : net.theta) t = t.unaryExpr([&](float v) { return v * float(1 + 0.1 * rng.uniform()); });
  const Network deep = deepen_network(net, 5);
  ASSERT_EQ(deep.layers(), 5);
  ASSERT_EQ(deep.s.size(), 4u);
  for (std::size_t l = 0; l < net.s.size(); ++l) EXPECT_EQ((deep.s[l] - net.s[l]).cwiseAbs().maxCoeff(), 0.0f);
  for (std::size_t l = net.s.size(); l < deep.s.size(); ++l) EXPECT_EQ((deep.s[l] - net.s.back()).cwiseAbs().maxCoeff(), 0.0f);
  for (std::size_t l = 0; l < 5; ++l)
    EXPECT_EQ((deep.theta[l] - net.theta[std::min<std::size_t>(l, 2)]).cwiseAbs().maxCoeff(), 0.0f) << l;
  EXPECT_EQ((deep.w - net.w).cwiseAbs().maxCoeff(), 0.0f);
  EXPECT_EQ((deep.decoder - net.decoder).cwiseAbs().maxCoeff(), 0.0f);
  // The same depth is the network itself; shallower cannot be.
  const Eigen::MatrixXf y = some_patches(capture("kodim03.png", 100, 100, 64, 64, 8, 2).raw, 4);
  EXPECT_EQ((lista_forward(deepen_network(net, 3), y) - lista_forward(net, y)).cwiseAbs().maxCoeff(), 0.0f);
  EXPECT_THROW(deepen_network(net, 2), UsageError);

  // Through the spec: the start is the saved model, deepened; its bytes are part of the spec.
  const fs::path dir = fs::temp_directory_path() / "phasebench_lista_init_from";
  fs::remove_all(dir);
  net.provenance["camera"] = kowa().config().to_json();
  net.provenance["psis"] = {8.0};
  save_network(net, dir);
  nlohmann::json j = {{"name", "deep"}, {"datasets", {{{"dir", "d"}}}}, {"atoms_per_psi", 48}, {"layers", 5}, {"init_from", dir.string()}};
  const ListaTrainSpec spec = parse_lista_train_spec(j);
  EXPECT_EQ(spec.resolved.at("init_from").at("network_sha256").get<std::string>().size(), 64u);
  const Network start = initial_network(spec);
  EXPECT_EQ(start.layers(), 5);
  EXPECT_EQ((lista_forward(start, y) - lista_forward(deep, y)).cwiseAbs().maxCoeff(), 0.0f);
  EXPECT_EQ(start.provenance.at("init").at("layers").get<int>(), 3);
  auto msg = [&](nlohmann::json k) {
    try {
      initial_network(parse_lista_train_spec(k));
    } catch (const UsageError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  nlohmann::json k = j;
  k["camera"] = "thesis-table2";
  EXPECT_NE(msg(k).find("init_from"), std::string::npos) << msg(k);
  EXPECT_NE(msg(k).find("camera"), std::string::npos) << msg(k);
  k = j;
  k["atoms_per_psi"] = 32;
  EXPECT_NE(msg(k).find("atoms_per_psi"), std::string::npos) << msg(k);
  k = j;
  k["layers"] = 2;
  EXPECT_NE(msg(k).find("layers"), std::string::npos) << msg(k);
  k = j;
  k["init_from"] = (dir / "missing").string();
  EXPECT_NE(msg(k).find("init_from"), std::string::npos) << msg(k);
  k["init_from"] = "";  // an empty name is a mistake, not "start from ISTA"
  EXPECT_NE(msg(k).find("init_from"), std::string::npos) << msg(k);
  fs::remove_all(dir);
}

TEST(ListaModel, SaveLoadRoundTripAndTamperingIsCaught) {
  const fs::path dir = fs::temp_directory_path() / "phasebench_lista_model";
  fs::remove_all(dir);
  Network net = network_from_ista(ista_dictionary(small_dictionary({8}), -1, 0.01), 3, Output::YCbCr422);
  net.provenance["cfa"] = "RGGB";
  save_network(net, dir);
  const Network back = load_network(dir);
  EXPECT_EQ(back.layers(), 3);
  EXPECT_EQ(back.output, Output::YCbCr422);
  EXPECT_EQ((back.s[1] - net.s[1]).cwiseAbs().maxCoeff(), 0.0f);
  EXPECT_EQ((back.decoder - net.decoder).cwiseAbs().maxCoeff(), 0.0f);
  EXPECT_THROW(restore_lista(Image(16, 16, 1, 0.5f), back, Cfa::BGGR, {}), UsageError);  // trained for RGGB
  {
    std::ofstream f(dir / "theta.npy", std::ios::binary | std::ios::app);
    f << "x";
  }
  try {
    load_network(dir);
    FAIL() << "tampered model loaded";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("theta.npy"), std::string::npos) << e.what();
  }
  EXPECT_THROW(load_network(dir / "missing"), UsageError);
  // A damaged or foreign network.json is named in a plain error, not a raw parser message.
  for (const char* text : {"{\"patch\": 8,", "[]", "{\"patch\": \"eight\"}"}) {
    std::ofstream(dir / "network.json") << text;
    try {
      load_network(dir);
      ADD_FAILURE() << "loaded a network.json of " << text;
    } catch (const UsageError& e) {
      EXPECT_NE(std::string(e.what()).find("network.json"), std::string::npos) << e.what();
    }
  }
  fs::remove_all(dir);
}

TEST(ListaModel, SpecValidationNamesTheField) {
  auto msg = [](const nlohmann::json& j) {
    try {
      parse_lista_train_spec(j);
    } catch (const UsageError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const nlohmann::json ok = {{"name", "x"}, {"datasets", {{{"dir", "d"}}}}};
  EXPECT_EQ(parse_lista_train_spec(ok).layers, 4);
  nlohmann::json j = ok;
  j["layers"] = 0;
  EXPECT_NE(msg(j).find("layers"), std::string::npos);
  j = ok;
  j["pairs"] = {{"stride", 3}};
  EXPECT_NE(msg(j).find("pairs.stride"), std::string::npos);
  j = ok;
  j["train"] = {{"optimiser", "adam"}};
  EXPECT_NE(msg(j).find("optimiser"), std::string::npos);
  j = ok;
  j.erase("datasets");
  EXPECT_NE(msg(j).find("datasets"), std::string::npos);
}

// --- the shipped models restore a held-out Kodak crop (kodim14, Psi = 8) as well as they did ---
constexpr double PINNED_T4_PSI8 = 1.9485, PINNED_T8_PSI8 = 1.9512, PINNED_T4_BLIND = 1.8272, PINNED_T8_BLIND = 1.8345;
TEST(ListaModel, ShippedModelsBeatTheDemosaicedRawOnAHeldOutImage) {
  const fs::path dir = default_models_dir();
  const auto cap = capture("kodim14.png", 200, 150, 256, 192, 8, 9);
  const Image ref = linear_to_srgb(cap.aif);
  const double raw = metrics::psnr(ref, linear_to_srgb(cap.preview), 1);
  int tested = 0;
  // Each shipped model's gain over the demosaiced raw on this held-out crop, pinned to a band of
  // +-0.05 dB around the value measured with it (2026-12-16; README "LISTA"): a retrained model, or
  // a change anywhere in the imaging and restore chain, shows here.
  const std::map<std::string, double> pinned = {{"t4-psi8", PINNED_T4_PSI8}, {"t8-psi8", PINNED_T8_PSI8},
                                                {"t4-blind", PINNED_T4_BLIND}, {"t8-blind", PINNED_T8_BLIND}};
  for (const auto& [name, gain] : pinned) {
    ASSERT_TRUE(fs::exists(dir / name / "network.json")) << "the shipped LISTA model " << name << " is missing from " << dir;
    const Network net = load_network(dir / name);
    const double p = metrics::psnr(ref, linear_to_srgb(restore_lista(cap.raw, net, Cfa::RGGB, {})), 1);
    std::printf("LISTA %s: %.4f dB over the raw %.4f dB\n", name.c_str(), p - raw, raw);
    EXPECT_NEAR(p - raw, gain, 0.05) << name;
    ++tested;
  }
  EXPECT_EQ(tested, 4);
}

}  // namespace
}  // namespace phasebench::lista
