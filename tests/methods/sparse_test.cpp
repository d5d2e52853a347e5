// K-SVD, patches, the multi-focus Bayer dictionary, EDOF restore and sparse depth.
#include <gtest/gtest.h>

#include <dlfcn.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>

#include "phasebench/core/error.h"
#include "phasebench/core/image_io.h"
#include "phasebench/core/npy.h"
#include "phasebench/core/rng.h"
#include "phasebench/core/sha256.h"
#include "phasebench/methods/sparse/decoder.h"
#include "phasebench/methods/sparse/depth.h"
#include "phasebench/methods/sparse/dictionary.h"
#include "phasebench/methods/sparse/edof.h"
#include "phasebench/methods/sparse/ksvd.h"
#include "phasebench/methods/sparse/multifocus.h"
#include "phasebench/methods/sparse/omp.h"
#include "phasebench/methods/sparse/patches.h"
#include "phasebench/metrics/image_metrics.h"
#include "phasebench/simulate/capture.h"
#include "phasebench/simulate/dataset.h"
#include "phasebench/simulate/sensor.h"

namespace phasebench::sparse {
namespace {
namespace fs = std::filesystem;
using simulate::Cfa;

const fs::path kShared = PHASEBENCH_SHARED_DATA;
const fs::path kModel = fs::path(PHASEBENCH_SOURCE_DIR) / "models" / "sparse" / "natural-192";

simulate::CameraConfig kowa() { return simulate::load_camera("thesis-kowa"); }

// --- K-SVD: the synthetic experiment of Aharon et al. (2006) ---
TEST(Ksvd, RecoversAGeneratingDictionaryAndLowersTheErrorEachIteration) {
  const int n = 20, k = 50, signals = 1500, s = 3;
  std::mt19937_64 g(11);
  std::normal_distribution<double> nd;
  Eigen::MatrixXd truth(n, k);
  for (int j = 0; j < k; ++j)
    for (int i = 0; i < n; ++i) truth(i, j) = nd(g);
  normalise_columns(truth);
  Eigen::MatrixXd x = Eigen::MatrixXd::Zero(n, signals);
  std::uniform_int_distribution<int> pick(0, k - 1);
  for (int i = 0; i < signals; ++i) {
    for (int t = 0; t < s; ++t) x.col(i) += nd(g) * truth.col(pick(g));
    for (int r = 0; r < n; ++r) x(r, i) += 0.01 * nd(g);
  }
  for (bool exact : {false, true}) {
    KsvdOptions opt;
    opt.atoms = k;
    opt.iterations = 40;
    opt.sparsity = s;
    opt.exact_update = exact;
    KsvdReport rep;
    const Eigen::MatrixXd d = ksvd(x, opt, &rep);
    ASSERT_EQ(rep.rmse.size(), 41u);
    ASSERT_EQ(rep.rmse_after_update.size(), 40u);
    // The atom update never raises the error of the codes it was given (Eq. 33-34: each rank-one
    // step is a least-squares optimum). The greedy recoding and atom replacement can, a little.
    for (std::size_t i = 0; i < rep.rmse_after_update.size(); ++i)
      EXPECT_LE(rep.rmse_after_update[i], rep.rmse[i] * (1 + 1e-12)) << "iteration " << i << " exact " << exact;
    EXPECT_LT(rep.rmse.back(), 0.5 * rep.rmse.front());
    int recovered = 0;
    for (int j = 0; j < k; ++j) recovered += (d.transpose() * truth.col(j)).cwiseAbs().maxCoeff() > 0.99;
    EXPECT_GE(recovered, 40) << "exact " << exact;  // >= 80 % of the atoms
    for (int j = 0; j < k; ++j) EXPECT_NEAR(d.col(j).norm(), 1.0, 1e-12);
  }
}

TEST(Ksvd, RejectsTooFewOrZeroSignals) {
  KsvdOptions opt;
  opt.atoms = 10;
  EXPECT_THROW(ksvd(Eigen::MatrixXd::Ones(4, 5), opt), UsageError);
  Eigen::MatrixXd x = Eigen::MatrixXd::Ones(4, 20);
  x.col(3).setZero();
  EXPECT_THROW(ksvd(x, opt), UsageError);
}

// --- patches ---
TEST(Patches, GridCoversEveryPixelAndAveragingReassemblesTheImage) {
  Image img(13, 11, 3);
  for (std::size_t i = 0; i < img.data.size(); ++i) img.data[i] = float(std::sin(0.37 * double(i)));
  for (int stride : {1, 2, 3, 8}) {
    const Origins o = patch_grid(13, 11, 8, stride);
    Image sum(13, 11, 3), w(13, 11, 1);
    accumulate_patches(sum, w, extract_patches(img, o, 8), o, 8);
    for (float v : w.data) EXPECT_GE(v, 1.0f);
    const Image back = average_patches(sum, w);
    for (std::size_t i = 0; i < img.data.size(); ++i) EXPECT_NEAR(back.data[i], img.data[i], 1e-6);
  }
  EXPECT_THROW(patch_grid(7, 20, 8, 2), UsageError);
}

// A weighted average of estimates that agree is that estimate, whatever the weights; with patches
// that disagree it is sum(w v) / sum(w), checked against the weights written out per pixel.
TEST(Patches, WindowedAveragingKeepsConsistentPatchesAndWeightsTheCentre) {
  Image img(13, 11, 3);
  for (std::size_t i = 0; i < img.data.size(); ++i) img.data[i] = float(std::sin(0.37 * double(i)) + 2);
  for (double sigma : {0.1, 1.0, 2.5, 64.0})
    for (int stride : {1, 2, 3}) {
      const Origins o = patch_grid(13, 11, 8, stride);
      Image sum(13, 11, 3), w(13, 11, 1);
      accumulate_patches(sum, w, extract_patches(img, o, 8), o, 8, patch_window(8, sigma));
      for (float v : w.data) EXPECT_GT(v, 0.0f);
      const Image back = average_patches(sum, w);
      for (std::size_t i = 0; i < img.data.size(); ++i) EXPECT_NEAR(back.data[i], img.data[i], 1e-5) << sigma;
    }
  const std::vector<float> win = patch_window(4, 1.0);
  EXPECT_FLOAT_EQ(win[0], float(std::exp(-(1.5 * 1.5 * 2) / 2.0)));  // corner (0, 0): r^2 = 2 * 1.5^2
  EXPECT_FLOAT_EQ(win[1 * 4 + 1], float(std::exp(-(0.5 * 0.5 * 2) / 2.0)));
  for (float v : patch_window(4, 0.0)) EXPECT_EQ(v, 1.0f);
  // Two 4x4 patches of constant value 1 and 3 at x0 = 0 and 2 on a 6x4 image: where they overlap
  // (x = 2, 3) the first patch's columns 2, 3 meet the second's columns 0, 1.
  const Origins two = {{0, 0}, {2, 0}};
  Eigen::MatrixXd v(16, 2);
  v.col(0).setConstant(1.0);
  v.col(1).setConstant(3.0);
  Image s(6, 4, 1), wt(6, 4, 1);
  accumulate_patches(s, wt, v, two, 4, win);
  const Image avg = average_patches(s, wt);
  for (int y = 0; y < 4; ++y)
    for (int x = 2; x < 4; ++x) {
      const double a = win[std::size_t(y) * 4 + x], b = win[std::size_t(y) * 4 + (x - 2)];
      EXPECT_NEAR(avg.at(x, y), (1.0 * a + 3.0 * b) / (a + b), 1e-6);
    }
  EXPECT_THROW(patch_window(8, -1.0), UsageError);
  EXPECT_THROW(patch_window(8, std::nan("")), UsageError);
  EXPECT_THROW(accumulate_patches(s, wt, v, two, 4, patch_window(3, 1.0)), Error);
}

// The accumulation runs in bands of rows on several threads; every pixel must still get the same
// additions in the same order as one sequential pass over the patches, to the bit (patch sizes and
// images chosen so that patches straddle band edges and the last rows).
TEST(Patches, AccumulationInBandsIsTheSequentialSumToTheBit) {
  for (const auto& [W, H, p, stride] : std::vector<std::array<int, 4>>{{37, 29, 8, 1}, {64, 70, 8, 2}, {9, 17, 5, 3}, {8, 8, 8, 1}}) {
    Image img(W, H, 3);
    for (std::size_t i = 0; i < img.data.size(); ++i) img.data[i] = float(std::sin(0.37 * double(i)) * 1.7 + 0.3);
    const Origins o = patch_grid(W, H, p, stride);
    Eigen::MatrixXd v = extract_patches(img, o, p);
    v.array() += 1e-3 * Eigen::ArrayXXd::Random(v.rows(), v.cols());  // overlapping patches disagree
    const std::vector<float> win = patch_window(p, 1.7);
    Image sum(W, H, 3), w(W, H, 1), want_sum(W, H, 3), want_w(W, H, 1);
    accumulate_patches(sum, w, v, o, p, win);
    for (std::size_t i = 0; i < o.size(); ++i)
      for (int y = 0; y < p; ++y)
        for (int x = 0; x < p; ++x) {
          const float wt = win[std::size_t(y) * p + x];
          for (int c = 0; c < 3; ++c)
            want_sum.at(o[i].first + x, o[i].second + y, c) += wt * static_cast<float>(v((c * p + y) * p + x, Eigen::Index(i)));
          want_w.at(o[i].first + x, o[i].second + y) += wt;
        }
    ASSERT_EQ(sum.data, want_sum.data) << W << "x" << H;
    ASSERT_EQ(w.data, want_w.data) << W << "x" << H;
  }
}

TEST(Patches, ChannelDcRemovalLeavesZeroMeanPerChannel) {
  Eigen::MatrixXd p = Eigen::MatrixXd::Random(3 * 64, 5);
  const Eigen::MatrixXd before = p;
  const Eigen::MatrixXd dc = remove_channel_dc(p, 3);
  for (int c = 0; c < 3; ++c)
    for (int j = 0; j < 5; ++j) {
      EXPECT_NEAR(p.block(c * 64, j, 64, 1).mean(), 0.0, 1e-12);
      EXPECT_NEAR(dc(c, j), before.block(c * 64, j, 64, 1).mean(), 1e-12);
    }
}

// --- dictionary ---
TEST(Dictionary, LowFrequencySelectionRanksSmoothBeforeBusyAtoms) {
  Eigen::MatrixXd a(3 * 64, 3);
  for (int c = 0; c < 3; ++c)
    for (int y = 0; y < 8; ++y)
      for (int x = 0; x < 8; ++x) {
        const int i = (c * 8 + y) * 8 + x;
        a(i, 0) = ((x + y) % 2) ? 1 : -1;        // checkerboard: Nyquist
        a(i, 1) = std::cos(M_PI * (x + 0.5) / 8);  // half a cycle across the patch
        a(i, 2) = std::cos(M_PI * (y + 0.5) / 2);  // two cycles
      }
  normalise_columns(a);
  const auto order = lowest_frequency_atoms(a, 8, 3, 3);
  EXPECT_EQ(order, (std::vector<int>{1, 2, 0}));
  const auto s = atom_spectral_spread(a, 8, 3);
  EXPECT_NEAR(s[0], 0.5, 1e-12);  // all energy at (1/2, 1/2): |f|^2 = 0.5
}

TEST(Dictionary, ShippedModelLoadsAndIsCheckedAgainstItsHash) {
  const Dictionary d = load_dictionary(kModel);
  EXPECT_EQ(d.patch, 8);
  EXPECT_EQ(d.atoms.rows(), 192);
  EXPECT_GE(d.size(), 128);
  EXPECT_TRUE(d.provenance.contains("command"));
  for (int k = 0; k < d.size(); ++k) EXPECT_NEAR(d.atoms.col(k).norm(), 1.0, 1e-12);
  // A copy with one changed byte is refused.
  const fs::path tmp = fs::temp_directory_path() / "phasebench_dict_test";
  fs::remove_all(tmp);
  save_dictionary(d, tmp);
  EXPECT_NO_THROW(load_dictionary(tmp));
  {
    std::fstream f(tmp / "dictionary.npy", std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(200);
    f.put('\x7f');
  }
  EXPECT_THROW(load_dictionary(tmp), UsageError);
  // A damaged or foreign dictionary.json is named in a plain error, not a raw parser message.
  for (const char* text : {"{\"patch\": 8,", "[1, 2]", "{\"patch\": \"eight\", \"channels\": 3}"}) {
    std::ofstream(tmp / "dictionary.json") << text;
    try {
      load_dictionary(tmp);
      ADD_FAILURE() << "loaded a dictionary.json of " << text;
    } catch (const UsageError& e) {
      EXPECT_NE(std::string(e.what()).find("dictionary.json"), std::string::npos) << e.what();
    }
  }
  fs::remove_all(tmp);
}

// --- multi-focus dictionary ---
// A dictionary trained on a render set finds each of its images again although every render is
// called rgb.exr: each record is matched by name and content (a name-only match took the first
// scene's file for every record and refused the dictionary as "changed").
TEST(Dictionary, TrainingFilesOfARenderSetAreFoundByContentNotOnlyName) {
  const fs::path root = fs::temp_directory_path() / "phasebench-dict-sources";
  fs::remove_all(root);
  for (int k = 0; k < 3; ++k) {
    fs::create_directories(root / "items" / ("s" + std::to_string(k)));
    std::ofstream(root / "items" / ("s" + std::to_string(k)) / "rgb.exr") << "scene " << k;
  }
  Dictionary d;
  d.provenance["image_sources"] = {(root / "items").string()};
  d.provenance["sources"] = nlohmann::json::array();
  for (int k : {0, 1, 2})
    d.provenance["sources"].push_back({{"file", "rgb.exr"}, {"sha256", sha256_file(root / "items" / ("s" + std::to_string(k)) / "rgb.exr")}});
  std::vector<fs::path> f = dictionary_training_files(d);
  ASSERT_EQ(f.size(), 3u);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(f[k], root / "items" / ("s" + std::to_string(k)) / "rgb.exr");
  // A scene added to the source since is not a training image.
  fs::create_directories(root / "items" / "s3");
  std::ofstream(root / "items" / "s3" / "rgb.exr") << "scene 3";
  EXPECT_EQ(dictionary_training_files(d).size(), 3u);
  // A training image that changed is named.
  std::ofstream(root / "items" / "s1" / "rgb.exr") << "edited";
  try {
    dictionary_training_files(d);
    ADD_FAILURE() << "a changed training image was accepted";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("has changed"), std::string::npos) << e.what();
  }
  fs::remove_all(root);
}

// A dictionary trained on photographs' values samples the stored values (not their linear light),
// says so in its provenance, and its learned atom blur reads the training images the same way.
TEST(Dictionary, PhotoValuesTrainingReadsTheStoredValues) {
  const fs::path root = fs::temp_directory_path() / "phasebench-dict-values";
  fs::remove_all(root);
  fs::create_directories(root);
  Image img(24, 24, 3);
  Rng rng(4);
  for (auto& v : img.data) v = float(0.2 + 0.6 * rng.uniform());
  write_image(root / "a.png", img, WriteOptions{PixelType::UInt16});
  const std::vector<Image> lin = read_training_images({root / "a.png"}), val = read_training_images({root / "a.png"}, true);
  EXPECT_NEAR(val[0].at(5, 7, 1), img.at(5, 7, 1), 1e-4);
  EXPECT_NEAR(lin[0].at(5, 7, 1), srgb_to_linear(img.at(5, 7, 1)), 1e-4);
  DictionaryTrainingOptions o;
  o.samples = 200;
  o.trained_atoms = 12;
  o.atoms = 8;
  o.ksvd.iterations = 1;
  o.photo_values = true;
  const Dictionary dv = train_dictionary({root / "a.png"}, o);
  EXPECT_TRUE(trained_on_values(dv));
  o.photo_values = false;
  const Dictionary dl = train_dictionary({root / "a.png"}, o);
  EXPECT_FALSE(trained_on_values(dl));
  EXPECT_FALSE(dl.provenance.contains("photo_encoding"));  // older dictionaries keep their bytes
  Dictionary with_files = dv;
  with_files.provenance["image_sources"] = {root.string()};
  EXPECT_TRUE(context_from_dictionary(with_files).photo_values);
  fs::remove_all(root);
}

TEST(MultiFocus, ZeroContextBlurEqualsAFullConvolutionOfTheZeroPaddedAtom) {
  // Kernels with no symmetry (random taps, unit sum), so a flipped or transposed blur fails.
  std::vector<simulate::Kernel> k(3);
  Rng rng(17);
  for (int c = 0; c < 3; ++c) {
    k[c].size = 7 + 2 * c;
    k[c].v.resize(std::size_t(k[c].size) * k[c].size);
    double sum = 0;
    for (auto& v : k[c].v) sum += v = rng.uniform();
    for (auto& v : k[c].v) v /= sum;
  }
  const Eigen::MatrixXd atoms = Eigen::MatrixXd::Random(192, 4);
  const Eigen::MatrixXd b = blur_atoms(atoms, k, 8);
  for (int c = 0; c < 3; ++c) {
    const int r = k[c].size / 2, big = 8 + 2 * r;
    for (int a = 0; a < 4; ++a) {
      // Scatter every atom pixel through the whole kernel onto a zero canvas, then crop the centre.
      std::vector<double> canvas(std::size_t(big) * big, 0.0);
      for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 8; ++x)
          for (int v = 0; v < k[c].size; ++v)
            for (int u = 0; u < k[c].size; ++u)
              canvas[std::size_t(y + v) * big + (x + u)] += atoms((c * 8 + y) * 8 + x, a) * k[c].at(u, v);
      for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 8; ++x)
          EXPECT_NEAR(b((c * 8 + y) * 8 + x, a), canvas[std::size_t(y + r) * big + (x + r)], 1e-12);
    }
  }
  simulate::Kernel delta;
  delta.size = 3;
  delta.v = {0, 0, 0, 0, 1, 0, 0, 0, 0};
  const Eigen::MatrixXd id = blur_atoms(atoms, {delta, delta, delta}, 8);
  EXPECT_LT((id - atoms).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(MultiFocus, BayerOperatorSamplesLikeTheSensorMosaic) {
  Image rgb(12, 10, 3);
  for (std::size_t i = 0; i < rgb.data.size(); ++i) rgb.data[i] = float(i % 97) / 97.0f;
  for (Cfa cfa : {Cfa::RGGB, Cfa::GRBG, Cfa::GBRG, Cfa::BGGR}) {
    const Image m = simulate::mosaic(rgb, cfa);
    for (int py = 0; py < 2; ++py)
      for (int px = 0; px < 2; ++px) {
        const Eigen::MatrixXd b = bayer_operator(cfa, px, py, 8);
        const Eigen::VectorXd x = extract_patches(rgb, {{px, py}}, 8).col(0);
        const Eigen::VectorXd y = extract_patches(m, {{px, py}}, 8).col(0);
        EXPECT_LT((b * x - y).cwiseAbs().maxCoeff(), 1e-7) << to_string(cfa) << " phase " << px << py;
        EXPECT_TRUE((b.rowwise().sum().array() == 1.0).all());
      }
  }
}

TEST(MultiFocus, MosaicDcRemovalZeroesEachColoursMean) {
  const auto col = patch_cfa_colours(Cfa::RGGB, 1, 0, 8);
  Eigen::MatrixXd y = Eigen::MatrixXd::Random(64, 3);
  remove_mosaic_dc(y, col);
  for (int j = 0; j < 3; ++j)
    for (int c = 0; c < 3; ++c) {
      double s = 0;
      int n = 0;
      for (int i = 0; i < 64; ++i)
        if (col[i] == c) s += y(i, j), ++n;
      EXPECT_EQ(n, c == 1 ? 32 : 16);
      EXPECT_NEAR(s / n, 0.0, 1e-12);
    }
}

TEST(MultiFocus, LearnedContextBlurPredictsHeldOutBlurredPatchesBetterThanZeroContext) {
  const simulate::Optics optics(kowa());
  const Dictionary d = load_dictionary(kModel);
  ContextTraining t = context_from_dictionary(d);
  t.samples = 8000;
  const double psi = 8;
  const Eigen::MatrixXd learned = learn_blurred_atoms(d, optics, {psi}, t)[0];
  std::vector<simulate::Kernel> k;
  for (int c = 0; c < 3; ++c) k.push_back(optics.channel_psf(c, psi));
  const Eigen::MatrixXd zero = blur_atoms(d.atoms, k, 8);
  // Held out: a Kodak image (not a training image), sharp codes and the truly blurred patches.
  const Image img = read_linear_rgb(kShared / "kodak" / "kodim07.png");
  simulate::PsfCache psfs(optics);
  simulate::ImagingOptions io;
  io.model = simulate::BlurModel::Linear;
  const Image blurred = simulate::form_coded_image(img, simulate::constant_psi_map(optics.config(), img.width, img.height, psi), psfs, io);
  const Origins o = patch_grid(img.width, img.height, 8, 13);
  Eigen::MatrixXd x = extract_patches(img, o, 8), y = extract_patches(blurred, o, 8);
  remove_channel_dc(x, 3);
  remove_channel_dc(y, 3);
  OmpOptions omp;
  omp.max_atoms = 8;
  const Eigen::MatrixXd z = BatchOmp(d.atoms).encode(x, omp).dense(d.size());
  const double e_learned = (y - learned * z).squaredNorm(), e_zero = (y - zero * z).squaredNorm();
  EXPECT_LT(e_learned, 0.8 * e_zero) << "learned " << e_learned << " zero-context " << e_zero;
}

// The learned DC shift (MultiFocusOptions::predict_dc) predicts how far a held-out blurred patch's
// per-channel mean lies from its sharp patch's: better than assuming no shift (what "dc": "raw" does).
TEST(MultiFocus, LearnedDcShiftPredictsHeldOutPatchMeans) {
  const simulate::Optics optics(kowa());
  const Dictionary d = load_dictionary(kModel);
  ContextTraining t = context_from_dictionary(d);
  t.samples = 8000;
  const double psi = 8;
  std::vector<Eigen::MatrixXd> shift;
  learn_blurred_atoms(d, optics, {psi}, t, &shift);
  ASSERT_EQ(shift.size(), 1u);
  ASSERT_EQ(shift[0].rows(), 3);
  ASSERT_EQ(shift[0].cols(), d.atoms.cols());
  const Image img = read_linear_rgb(kShared / "kodak" / "kodim07.png");  // held out
  simulate::PsfCache psfs(optics);
  simulate::ImagingOptions io;
  io.model = simulate::BlurModel::Linear;
  const Image blurred = simulate::form_coded_image(img, simulate::constant_psi_map(optics.config(), img.width, img.height, psi), psfs, io);
  const Origins o = patch_grid(img.width, img.height, 8, 13);
  Eigen::MatrixXd x = extract_patches(img, o, 8), y = extract_patches(blurred, o, 8);
  const Eigen::MatrixXd dx = remove_channel_dc(x, 3), dy = remove_channel_dc(y, 3);
  OmpOptions omp;
  omp.max_atoms = 8;
  const Eigen::MatrixXd z = BatchOmp(d.atoms).encode(x, omp).dense(d.size());
  const Eigen::MatrixXd truth = dy - dx;
  const double e_none = truth.squaredNorm(), e_learned = (truth - shift[0] * z).squaredNorm();
  std::printf("patch-mean shift: none %.4g, learned %.4g (sum of squares)\n", e_none, e_learned);
  EXPECT_LT(e_learned, 0.9 * e_none);  // measured 0.80 (2026-12-24): a modest predictor, but a real one
  // The cache returns the same shift (memory), and asking for it leaves the atoms as they were.
  std::vector<Eigen::MatrixXd> again;
  const Eigen::MatrixXd a1 = learn_blurred_atoms(d, optics, {psi}, t)[0], a2 = learn_blurred_atoms(d, optics, {psi}, t, &again)[0];
  EXPECT_EQ(a1, a2);
  EXPECT_EQ(again[0], shift[0]);
}

// Through the dictionary's columns (what restore_edof reads): on held-out mosaic patches, the raw's
// per-colour DC less the shift of each atom of the sharp code lies closer to the sharp patch's DC than
// the raw's DC alone.
TEST(MultiFocus, PredictedDcOfHeldOutMosaicPatchesIsCloserToTheSharpDc) {
  const simulate::Optics optics(kowa());
  const Dictionary d = load_dictionary(kModel);
  MultiFocusOptions mo;
  mo.psis = {8};
  mo.context = context_from_dictionary(d);
  mo.context.samples = 8000;
  mo.predict_dc = true;
  const MultiFocusDictionary dict(d, optics, mo);
  const Image img = read_linear_rgb(kShared / "kodak" / "kodim07.png");  // held out
  simulate::PsfCache psfs(optics);
  simulate::ImagingOptions io;
  io.model = simulate::BlurModel::Linear;
  const Image raw = simulate::mosaic(
      simulate::form_coded_image(img, simulate::constant_psi_map(optics.config(), img.width, img.height, 8), psfs, io),
      optics.config().sensor.cfa);
  const Origins o = patch_grid(img.width, img.height, 8, 14);  // even origins: CFA phase 0
  Eigen::MatrixXd x = extract_patches(img, o, 8), y = extract_patches(raw, o, 8);
  const Eigen::MatrixXd sharp_dc = remove_channel_dc(x, 3), raw_dc = remove_mosaic_dc(y, patch_cfa_colours(dict.cfa(), 0, 0, 8));
  OmpOptions omp;
  omp.max_atoms = 8;
  const Eigen::MatrixXd z = BatchOmp(d.atoms).encode(x, omp).dense(d.size());
  Eigen::MatrixXd shift = Eigen::MatrixXd::Zero(3, d.size());  // per sharp atom (dropped atoms: none)
  for (const auto& c : dict.sub(0, 0).columns)
    for (int ch = 0; ch < 3; ++ch) shift(ch, c.atom) = c.dc_shift[std::size_t(ch)];
  const double e_raw = (raw_dc - sharp_dc).squaredNorm(), e_predicted = (raw_dc - shift * z - sharp_dc).squaredNorm();
  std::printf("mosaic patch DC error: raw %.4g, predicted %.4g (sum of squares)\n", e_raw, e_predicted);
  EXPECT_LT(e_predicted, 0.95 * e_raw);  // measured 0.90 (2026-12-24)
}

// With zero-context blur the model is exact for one atom over a flat surround: a patch c + A d (d a
// sharp atom, c a colour) in a flat image of colour c images, noise-free, to c + crop(h * d) exactly,
// so the predicted DC restores the patch's colour c where the raw's DC is off by the atom's blurred mean.
TEST(Edof, PredictedDcRestoresTheColourOfAnAtomOnAFlatSurround) {
  const simulate::Optics optics(kowa());
  const Dictionary sharp = load_dictionary(kModel);
  MultiFocusOptions mo;
  mo.psis = {8};
  MultiFocusDictionary plain(sharp, optics, mo);
  mo.predict_dc = true;
  MultiFocusDictionary predicted(sharp, optics, mo);
  ASSERT_TRUE(predicted.predicts_dc());
  const int W = 176, H = 176, x0 = 88, y0 = 88, p = 8, atom = 5;
  const float colour[3] = {0.4f, 0.5f, 0.45f};
  Image img(W, H, 3);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x)
      for (int c = 0; c < 3; ++c) img.at(x, y, c) = colour[c];
  for (int c = 0; c < 3; ++c)
    for (int y = 0; y < p; ++y)
      for (int x = 0; x < p; ++x) img.at(x0 + x, y0 + y, c) += 0.6f * float(sharp.atoms((c * p + y) * p + x, atom));
  simulate::PsfCache psfs(optics);
  simulate::ImagingOptions io;
  io.model = simulate::BlurModel::Linear;
  const Image raw = simulate::mosaic(
      simulate::form_coded_image(img, simulate::constant_psi_map(optics.config(), W, H, 8), psfs, io), optics.config().sensor.cfa);
  EdofOptions eo;
  eo.stride = p;  // patches on the 8-px grid: (88, 88) is one of them, alone over its pixels
  eo.sub = 0;
  eo.noise_sigma_dn = 0.01;  // noise-free: an error target far below the atom's blurred energy
  EdofStats st;
  const Image a = restore_edof(raw, plain, eo), b = restore_edof(raw, predicted, eo, &st);
  EXPECT_GT(st.mean_atoms, 0);
  double raw_off = 0;
  for (int c = 0; c < 3; ++c) {
    double ma = 0, mb = 0;
    for (int y = 0; y < p; ++y)
      for (int x = 0; x < p; ++x) {
        ma += a.at(x0 + x, y0 + y, c) / (p * p);
        mb += b.at(x0 + x, y0 + y, c) / (p * p);
      }
    std::printf("channel %d: raw DC off by %.3g, predicted DC off by %.3g\n", c, ma - colour[c], mb - colour[c]);
    EXPECT_NEAR(mb, colour[c], 2e-5) << "channel " << c;
    raw_off += std::abs(ma - colour[c]);
  }
  EXPECT_GT(raw_off, 1e-3) << "the raw's DC should be off here";
}

// The disk cache beside the dictionary returns exactly what learning gives, for the same inputs only:
// another Psi, camera or training set is another key.
TEST(MultiFocus, ContextBlurDiskCacheIsExactAndKeyedByItsInputs) {
  const fs::path dir = fs::temp_directory_path() / ("pb_ctx_cache_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const simulate::Optics optics(kowa());
  const Dictionary d = load_dictionary(kModel);
  ContextTraining t = context_from_dictionary(d);
  t.samples = 3000;
  t.cache_dir = dir;
  const Eigen::MatrixXd fresh = learn_blurred_atoms(d, optics, {2.5}, t)[0];
  ASSERT_TRUE(fs::exists(dir));
  std::size_t files = 0;
  for (const auto& f : fs::directory_iterator(dir)) files += f.path().extension() == ".npy";
  EXPECT_EQ(files, 2u);  // the atoms and, under "dc-" + their key, the DC shift
  // Another training set is another key: nothing to read, and nothing to learn from.
  ContextTraining none = t;
  none.files.clear();
  EXPECT_THROW(learn_blurred_atoms(d, optics, {2.5}, none), UsageError);
  // With the process's memory cleared the atoms come from the file: a value planted in it shows.
  fs::path file, dc_file;
  for (const auto& f : fs::directory_iterator(dir)) (f.path().filename().string().rfind("dc-", 0) == 0 ? dc_file : file) = f.path();
  ASSERT_FALSE(file.empty());
  ASSERT_FALSE(dc_file.empty());
  std::vector<Eigen::MatrixXd> fresh_dc;
  learn_blurred_atoms(d, optics, {2.5}, t, &fresh_dc);  // from memory
  for (const fs::path& f : {file, dc_file}) {
    NpyArray a = read_npy(f);
    reinterpret_cast<double*>(a.bytes.data())[0] += 1.0;
    write_npy(f, a);
  }
  clear_learned_atoms_memory_cache();
  std::vector<Eigen::MatrixXd> again_dc;
  const Eigen::MatrixXd again = learn_blurred_atoms(d, optics, {2.5}, t, &again_dc)[0];
  EXPECT_EQ(again(0, 0), fresh(0, 0) + 1.0);
  EXPECT_EQ((again - fresh).cwiseAbs().maxCoeff(), 1.0);
  ASSERT_EQ(again_dc.size(), 1u);
  EXPECT_EQ(again_dc[0](0, 0), fresh_dc[0](0, 0) + 1.0);
  EXPECT_EQ((again_dc[0] - fresh_dc[0]).cwiseAbs().maxCoeff(), 1.0);
  // The same learning without any cache gives the same atoms (the cache stores float64 exactly).
  ContextTraining uncached = t;
  uncached.cache_dir.clear();
  uncached.samples = 3001;  // a key not in the in-memory cache either ...
  const Eigen::MatrixXd other = learn_blurred_atoms(d, optics, {2.5}, uncached)[0];
  EXPECT_GT((other - fresh).cwiseAbs().maxCoeff(), 0.0);  // ... so it is learned, and differs
  files = 0;
  for (const auto& f : fs::directory_iterator(dir)) files += f.path().extension() == ".npy";
  EXPECT_EQ(files, 2u);
  fs::remove_all(dir);
}

// Learned atoms are the same bytes whatever the BLAS thread count: OpenBLAS splits the long
// products Z Z^T and Z Y^T (30 000 terms) over its threads and rounds them differently, which the
// greedy pursuit downstream amplifies.
TEST(MultiFocus, LearnedAtomsIndependentOfTheBlasThreadCount) {
  auto set_blas = reinterpret_cast<void (*)(int)>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"));
  if (!set_blas) GTEST_SKIP() << "the BLAS is not OpenBLAS";
  const simulate::Optics optics(kowa());
  const Dictionary d = load_dictionary(kModel);
  ContextTraining t = context_from_dictionary(d);
  t.cache_dir.clear();
  t.samples = 30000;  // the default: long enough for OpenBLAS to split the inner dimension
  std::vector<Eigen::MatrixXd> runs;
  for (int threads : {1, 2, 3}) {
    set_blas(threads);
    clear_learned_atoms_memory_cache();
    runs.push_back(learn_blurred_atoms(d, optics, {6.0}, t)[0]);
  }
  set_blas(2);
  EXPECT_EQ((runs[1] - runs[0]).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((runs[2] - runs[0]).cwiseAbs().maxCoeff(), 0.0);
}

// --- restore and depth on simulated captures ---
struct Scene {
  Image aif, raw, preview, psi;
};
Scene capture(const Image& aif, const Image& psi, std::uint64_t seed) {
  const simulate::Optics optics(kowa());
  simulate::PsfCache psfs(optics);
  const auto m = simulate::psi_map_from_psi(optics.config(), psi);
  const auto cap = simulate::simulate_capture(aif, m, psfs, optics.config().sensor, {}, seed);
  return {aif, cap.raw, cap.preview, psi};
}

double srgb_psnr(const Image& a, const Image& b) { return metrics::psnr(linear_to_srgb(a), linear_to_srgb(b), 1.0); }

constexpr double kPinnedOmpGainDb = 2.6657;
TEST(Edof, BlindRestoreBeatsTheDemosaicedRawOnAHeldOutImage) {
  const simulate::Optics optics(kowa());
  const Dictionary d = load_dictionary(kModel);
  MultiFocusOptions mo;
  mo.context = context_from_dictionary(d);
  mo.context.samples = 10000;
  const MultiFocusDictionary dict(d, optics, mo);
  const Image aif = crop(read_linear_rgb(kShared / "kodak" / "kodim07.png"), 200, 100, 256, 192);
  const Scene s = capture(aif, Image(256, 192, {"Psi"}, 6.0f), 3);
  EdofStats st;
  const Image r = restore_edof(s.raw, dict, {}, &st);
  const double p_raw = srgb_psnr(aif, s.preview), p_omp = srgb_psnr(aif, r);
  // The shipped dictionary's gain on this held-out crop, pinned to +-0.05 dB of the value measured
  // with it (2026-12-16): a retrained dictionary or a change in the chain shows here.
  std::printf("OMP blind: %.4f dB over the raw %.4f dB\n", p_omp - p_raw, p_raw);
  EXPECT_NEAR(p_omp - p_raw, kPinnedOmpGainDb, 0.05) << "raw " << p_raw << " omp " << p_omp;
  EXPECT_GT(st.mean_atoms, 0.5);
  // Same input, same bytes.
  const Image r2 = restore_edof(s.raw, dict, {});
  EXPECT_EQ(r.data, r2.data);
}

// Patches other than 8x8 (`sparse train --patch`): a 12-px dictionary is trained, saved and loaded
// with its size, its atoms are unit-norm and DC-free per channel, and the blind restore with it beats
// the raw on a held-out crop; a raw smaller than one patch is refused.
TEST(Edof, TwelvePixelPatchesTrainSaveAndRestore) {
  DictionaryTrainingOptions o;
  o.patch = 12;
  o.samples = 6000;
  o.trained_atoms = 96;
  o.atoms = 72;
  o.ksvd.iterations = 3;
  const std::vector<fs::path> files = {kShared / "natural" / "brick.png", kShared / "natural" / "chelsea.png",
                                       kShared / "natural" / "coffee.png"};
  Dictionary trained = train_dictionary(files, o);
  trained.provenance["image_sources"] = std::vector<std::string>{};
  const fs::path dir = fs::temp_directory_path() / "phasebench-dict-p12";
  fs::remove_all(dir);
  save_dictionary(trained, dir);
  const Dictionary d = load_dictionary(dir);
  fs::remove_all(dir);
  ASSERT_EQ(d.patch, 12);
  ASSERT_EQ(d.atoms.rows(), 3 * 12 * 12);
  ASSERT_EQ(d.size(), 72);
  for (int a = 0; a < d.size(); ++a) {
    EXPECT_NEAR(d.atoms.col(a).norm(), 1.0, 1e-5);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(d.atoms.col(a).segment(c * 144, 144).sum(), 0.0, 1e-5);
  }
  const simulate::Optics optics(kowa());
  MultiFocusOptions mo;  // learned context blur from the same three images
  for (const auto& im : read_training_images(files)) mo.context.images.push_back(im);
  mo.context.samples = 6000;
  const MultiFocusDictionary dict(d, optics, mo);
  const Image aif = crop(read_linear_rgb(kShared / "kodak" / "kodim07.png"), 200, 100, 256, 192);
  const Scene s = capture(aif, Image(256, 192, {"Psi"}, 6.0f), 3);
  EdofStats st;
  const Image r = restore_edof(s.raw, dict, {}, &st);
  ASSERT_EQ(r.width, 256);
  ASSERT_EQ(r.height, 192);
  const double gain = srgb_psnr(aif, r) - srgb_psnr(aif, s.preview);
  std::printf("12-px OMP blind: %.3f dB over the raw\n", gain);
  EXPECT_GT(gain, 1.0);
  EXPECT_GT(st.mean_atoms, 0.5);
  EXPECT_THROW(restore_edof(Image(10, 10, 1, 0.5f), dict, {}), UsageError);
}

TEST(Edof, HardCasesGiveFiniteImagesInRange) {
  const simulate::Optics optics(kowa());
  const MultiFocusDictionary dict(load_dictionary(kModel), optics, {});  // zero-context: no training images needed
  std::vector<Image> raws = {Image(8, 8, 1, 0.3f), Image(13, 9, 1, 0.5f), Image(32, 24, 1, 0.0f), Image(32, 24, 1, 1.0f)};
  Image noisy(33, 17, 1);
  std::mt19937 g(1);
  for (float& v : noisy.data) v = float(g() % 256) / 255.0f;
  raws.push_back(noisy);
  for (double noise : {3.0, 0.0}) {  // zero noise: error target 0, sparsity limit only
    EdofOptions eo;
    eo.noise_sigma_dn = noise;
    for (const Image& raw : raws) {
      const Image r = restore_edof(raw, dict, eo);
      ASSERT_EQ(r.width, raw.width);
      for (float v : r.data) ASSERT_TRUE(std::isfinite(v) && v >= 0 && v <= 1);
    }
  }
  // A flat raw restores to the same flat grey (its DC), with no atoms.
  EdofStats st;
  const Image flat = restore_edof(Image(16, 16, 1, 0.25f), dict, {}, &st);
  for (float v : flat.data) EXPECT_NEAR(v, 0.25f, 1e-6);
  EXPECT_EQ(st.mean_atoms, 0.0);
  EXPECT_THROW(restore_edof(Image(7, 7, 1), dict, {}), UsageError);
  EXPECT_THROW(restore_edof(Image(8, 8, 3), dict, {}), UsageError);
  Image bad(8, 8, 1);
  bad.data[5] = NAN;
  EXPECT_THROW(restore_edof(bad, dict, {}), UsageError);
}

TEST(SparseDepth, TellsANearHalfFromAFarHalf) {
  const simulate::Optics optics(kowa());
  const Dictionary d = load_dictionary(kModel);
  MultiFocusOptions mo;
  mo.psis = {0, 2, 4, 6, 8};
  mo.context = context_from_dictionary(d);
  mo.context.samples = 10000;
  const MultiFocusDictionary dict(d, optics, mo);
  const int w = 256, h = 160;
  const Image a = crop(read_linear_rgb(kShared / "kodak" / "kodim01.png"), 200, 150, w, h);
  Image psi(w, h, {"Psi"}, 0.0f);
  for (int y = 0; y < h; ++y)
    for (int x = w / 2; x < w; ++x) psi.at(x, y) = 8.0f;
  const Scene s = capture(a, psi, 5);
  const SparseDepth r = estimate_sparse_depth(s.raw, dict, {});
  double left = 0, right = 0, mean_l = 0, mean_r = 0;
  int nl = 0, nr = 0;
  for (int y = 16; y < h - 16; ++y)
    for (int x = 16; x < w - 16; ++x) {
      ASSERT_TRUE(std::isfinite(r.psi.at(x, y)));
      if (x < w / 2 - 24) left += std::abs(r.psi.at(x, y) - 0.0), mean_l += r.psi.at(x, y), ++nl;
      if (x > w / 2 + 24) right += std::abs(r.psi.at(x, y) - 8.0), mean_r += r.psi.at(x, y), ++nr;
    }
  // Measured 2026-12-14 with the shipped dictionary: MAD 0.93 (left) and 2.07 (right), 56 % of
  // pixels filled; a uniform guess over {0, ..., 8} would give 4.
  EXPECT_LT(left / nl, 1.5);
  EXPECT_LT(right / nr, 2.6);
  EXPECT_GT(mean_r / nr, mean_l / nl + 3.0) << "the near half must read clearly nearer";
  std::cerr << "MAD left " << left / nl << " right " << right / nr << " filled " << r.filled_fraction << "\n";
  // Flat input: nothing votes, everything is filled, confidence 0, Psi finite.
  const SparseDepth f = estimate_sparse_depth(Image(40, 24, 1, 0.5f), dict, {});
  EXPECT_DOUBLE_EQ(f.filled_fraction, 1.0);
  for (float v : f.confidence.data) EXPECT_EQ(v, 0.0f);
  for (float v : f.psi.data) EXPECT_TRUE(std::isfinite(v));
}

TEST(SparseMethods, DatasetBuilderHardCasesGiveNoNanAndNoCrash) {
  const fs::path dir = fs::temp_directory_path() / "phasebench_sparse_hard";
  fs::remove_all(dir);
  const auto spec = simulate::load_dataset_spec(fs::path(PHASEBENCH_SOURCE_DIR) / "configs" / "datasets" / "hard.json");
  simulate::build_dataset(spec, dir);
  const simulate::Optics optics(kowa());
  MultiFocusOptions mo;
  mo.psis = {-4, 0, 4, 8, 10};  // the range ends included
  const MultiFocusDictionary dict(load_dictionary(kModel), optics, mo);
  int restored = 0, refused = 0;
  for (const auto& item : fs::directory_iterator(dir / "items")) {
    const Image raw = read_image(item.path() / "raw.png");
    if (raw.width < 8 || raw.height < 8) {  // smaller than one patch: a clear error, not a crash
      EXPECT_THROW(restore_edof(raw, dict, {}), UsageError) << item.path();
      EXPECT_THROW(estimate_sparse_depth(raw, dict, {}), UsageError) << item.path();
      ++refused;
      continue;
    }
    const Image r = restore_edof(raw, dict, {});
    for (float v : r.data) ASSERT_TRUE(std::isfinite(v) && v >= 0 && v <= 1) << item.path();
    const SparseDepth d = estimate_sparse_depth(raw, dict, {});
    for (float v : d.psi.data) ASSERT_TRUE(std::isfinite(v) && v >= -4 && v <= 10) << item.path();
    for (float v : d.confidence.data) ASSERT_TRUE(v >= 0 && v <= 1) << item.path();
    ++restored;
  }
  EXPECT_GE(restored, 8);
  std::cerr << restored << " hard items restored, " << refused << " refused as smaller than a patch\n";
  fs::remove_all(dir);
}

}  // namespace
// ---- learned EDOF decoder (decoder.h): the regression against its dense formula and known answers.
namespace {
SparseCodes random_codes(int signals, int atoms, int max_count, std::mt19937& g) {
  SparseCodes z;
  z.signals = signals;
  z.stride = max_count;
  z.count.assign(std::size_t(signals), 0);
  z.atom.assign(std::size_t(signals) * max_count, 0);
  z.coef.assign(std::size_t(signals) * max_count, 0.0);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < signals; ++i) {
    std::vector<int> pool(std::size_t(atoms - 1));  // the last atom is never used
    for (int a = 0; a < atoms - 1; ++a) pool[std::size_t(a)] = a;
    std::shuffle(pool.begin(), pool.end(), g);
    z.count[std::size_t(i)] = int(g() % unsigned(max_count + 1));
    for (int j = 0; j < z.count[std::size_t(i)]; ++j) {
      z.atom[std::size_t(i) * max_count + j] = pool[std::size_t(j)];
      z.coef[std::size_t(i) * max_count + j] = u(g);
    }
  }
  return z;
}
}  // namespace

// The oracle (omp-oracle) on patches that do not overlap (stride 8: each pixel in one patch): with
// the truth's DC and codes each patch is the truth's mean plus D times a plain Fig. 19 OMP of the
// truth's DC-free patch over D; with the DC alone it is the plain restore shifted by a constant per
// patch and channel, to the truth's mean; with the codes alone it is the former shifted likewise.
TEST(Edof, OracleTakesTheTruthsDcAndCodesAsStated) {
  const simulate::Optics optics(kowa());
  const Dictionary sharp = load_dictionary(kModel);
  const MultiFocusDictionary dict(sharp, optics, {});  // zero-context: no training images needed
  const int W = 40, H = 32, p = 8;
  Image truth(W, H, 3), raw(W, H, 1);
  std::mt19937 g(5);
  std::uniform_real_distribution<float> u(-0.03f, 0.03f);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x)
      for (int c = 0; c < 3; ++c)
        truth.at(x, y, c) = 0.5f + 0.1f * std::sin(0.7f * x + 1.3f * c) * std::cos(0.45f * y - c) + u(g);
  for (float& v : raw.data) v = 0.5f + u(g);
  EdofOptions eo;
  eo.stride = p;
  const Image plain = restore_edof(raw, dict, eo);
  EdofOracle both{&truth, true, true}, dc_only{&truth, true, false}, codes_only{&truth, false, true};
  const Image b = restore_edof(raw, dict, eo, nullptr, nullptr, &both);
  const Image d = restore_edof(raw, dict, eo, nullptr, nullptr, &dc_only);
  const Image k = restore_edof(raw, dict, eo, nullptr, nullptr, &codes_only);
  OmpOptions omp;
  omp.max_atoms = eo.max_atoms;
  const int pp = p * p;
  for (int y0 = 0; y0 < H; y0 += p)
    for (int x0 = 0; x0 < W; x0 += p) {
      Eigen::VectorXd t(3 * pp);
      double mean[3] = {0, 0, 0};
      for (int c = 0; c < 3; ++c)
        for (int y = 0; y < p; ++y)
          for (int x = 0; x < p; ++x) mean[c] += (t((c * p + y) * p + x) = truth.at(x0 + x, y0 + y, c)) / pp;
      for (int c = 0; c < 3; ++c) t.segment(c * pp, pp).array() -= mean[c];
      const PlainOmpResult r = plain_omp(sharp.atoms, t, omp);
      Eigen::VectorXd want = Eigen::VectorXd::Zero(3 * pp);
      for (std::size_t j = 0; j < r.atoms.size(); ++j) want += r.coefs[j] * sharp.atoms.col(r.atoms[j]);
      for (int c = 0; c < 3; ++c) {
        const double shift_d = d.at(x0, y0, c) - plain.at(x0, y0, c), shift_k = k.at(x0, y0, c) - b.at(x0, y0, c);
        double mean_b = 0, mean_d = 0;
        for (int y = 0; y < p; ++y)
          for (int x = 0; x < p; ++x) {
            const double w = std::clamp(mean[c] + want((c * p + y) * p + x), 0.0, 1.0);
            ASSERT_NEAR(b.at(x0 + x, y0 + y, c), w, 1e-5) << x0 + x << "," << y0 + y << "," << c;
            EXPECT_NEAR(d.at(x0 + x, y0 + y, c) - plain.at(x0 + x, y0 + y, c), shift_d, 1e-5);
            EXPECT_NEAR(k.at(x0 + x, y0 + y, c) - b.at(x0 + x, y0 + y, c), shift_k, 1e-5);
            mean_b += b.at(x0 + x, y0 + y, c) / pp;
            mean_d += d.at(x0 + x, y0 + y, c) / pp;
          }
        EXPECT_NEAR(mean_b, mean[c], 1e-5);
        EXPECT_NEAR(mean_d, mean[c], 1e-5);
      }
    }
  // The truth must be the raw's size; the oracle decodes with the sharp atoms only.
  const Image small(W - 2, H, 3, 0.5f);
  EdofOracle bad{&small, true, false};
  EXPECT_THROW(restore_edof(raw, dict, eo, nullptr, nullptr, &bad), Error);
  LearnedDecoder dec;
  for (int phase = 0; phase < 4; ++phase) dec.atoms[std::size_t(phase)] = physical_decoder(dict, phase);
  EXPECT_THROW(restore_edof(raw, dict, eo, nullptr, &dec, &dc_only), UsageError);
}

// One DC back-projection step is its definition: the restore without it, re-imaged through the told
// Psi by the brute direct sum (not the FFT path the restore uses), mosaicked and subtracted from the
// raw; per patch and colour the mean of that residual over the colour's sites, patches averaged as in
// the restore and added with the step. Mid-range values, so no clipping intervenes.
TEST(Edof, DcBackProjectionStepIsTheAveragedPatchMeanOfTheResidual) {
  const simulate::Optics optics(kowa());
  MultiFocusOptions mo;
  mo.psis = {3};  // a small kernel keeps the brute sum quick
  mo.predict_dc = true;
  const MultiFocusDictionary dict(load_dictionary(kModel), optics, mo);
  const int W = 36, H = 28, p = 8;
  Image truth(W, H, 3);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x)
      for (int c = 0; c < 3; ++c) truth.at(x, y, c) = 0.5f + 0.12f * std::sin(0.5f * x + c) * std::cos(0.3f * y + 0.5f * c);
  simulate::PsfCache psfs(optics);
  const auto map = simulate::constant_psi_map(optics.config(), W, H, 3);
  const Image raw = simulate::mosaic(simulate::coded_image_brute_linear(truth, map, psfs), optics.config().sensor.cfa);
  EdofOptions eo;
  eo.sub = 0;
  const Image x0 = restore_edof(raw, dict, eo);
  for (float v : x0.data) ASSERT_TRUE(v > 0.01f && v < 0.99f);
  eo.dc_iterations = 1;
  eo.dc_step = 0.8;
  const Image x1 = restore_edof(raw, dict, eo, nullptr, nullptr, nullptr, &psfs);
  const Image again = simulate::mosaic(simulate::coded_image_brute_linear(x0, map, psfs), optics.config().sensor.cfa);
  Image corr(W, H, 3), count(W, H, 1);
  const auto colours = patch_cfa_colours(dict.cfa(), 0, 0, p);
  for (const auto& [ox, oy] : patch_grid(W, H, p, eo.stride)) {
    double m[3] = {0, 0, 0};
    int n[3] = {0, 0, 0};
    for (int y = 0; y < p; ++y)
      for (int x = 0; x < p; ++x) {
        const int c = colours[std::size_t(y * p + x)];
        m[c] += raw.at(ox + x, oy + y, 0) - again.at(ox + x, oy + y, 0);
        ++n[c];
      }
    for (int y = 0; y < p; ++y)
      for (int x = 0; x < p; ++x) {
        count.at(ox + x, oy + y, 0) += 1;
        for (int c = 0; c < 3; ++c) corr.at(ox + x, oy + y, c) += float(eo.dc_step * m[c] / n[c]);
      }
  }
  double moved = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x)
      for (int c = 0; c < 3; ++c) {
        const double want = x0.at(x, y, c) + corr.at(x, y, c) / count.at(x, y, 0);
        ASSERT_NEAR(x1.at(x, y, c), want, 2e-5) << x << "," << y << "," << c;
        moved = std::max(moved, std::abs(double(x1.at(x, y, c) - x0.at(x, y, c))));
      }
  EXPECT_GT(moved, 1e-3);  // the step did something to check
  // Without the PSFs the step cannot be taken.
  EXPECT_THROW(restore_edof(raw, dict, eo), Error);
}

// Blind back-projection re-images each patch through the Psi its neighbourhood's codes favour: on a
// uniform Psi = 8 capture of a held-out photograph nearly every patch goes through Psi = 8, more than
// by each patch's own code alone, and the steps bring the estimate closer to the truth.
TEST(Edof, BlindDcBackProjectionVotesForThePsiOfTheNeighbourhood) {
  const simulate::Optics optics(kowa());
  MultiFocusOptions mo;
  mo.psis = {0, 4, 8};
  mo.predict_dc = true;
  const Dictionary d = load_dictionary(kModel);
  mo.context = context_from_dictionary(d);
  mo.context.samples = 8000;
  const MultiFocusDictionary dict(d, optics, mo);
  const Image aif = crop(read_linear_rgb(kShared / "kodak" / "kodim13.png"), 300, 100, 160, 128);
  const Scene s = capture(aif, Image(aif.width, aif.height, {"Psi"}, 8.0f), 11);
  simulate::PsfCache psfs(optics);
  EdofOptions eo;
  EdofStats plain_st, own, voted;
  const Image plain = restore_edof(s.raw, dict, eo, &plain_st);
  eo.dc_iterations = 2;
  eo.dc_vote_px = 0;
  restore_edof(s.raw, dict, eo, &own, nullptr, nullptr, &psfs);
  eo.dc_vote_px = 32;
  const Image r = restore_edof(s.raw, dict, eo, &voted, nullptr, nullptr, &psfs);
  ASSERT_EQ(voted.dc_psi_share.size(), 3u);
  EXPECT_TRUE(plain_st.dc_psi_share.empty());
  std::printf("share through Psi = 8: own code %.3f, voted %.3f\n", own.dc_psi_share[2], voted.dc_psi_share[2]);
  EXPECT_GT(voted.dc_psi_share[2], 0.95);
  EXPECT_GT(voted.dc_psi_share[2], own.dc_psi_share[2]);
  EXPECT_GT(srgb_psnr(s.aif, r), srgb_psnr(s.aif, plain));
}

TEST(Decoder, ThePhysicalDecoderRestoresWhatTheSharpAtomsRestore) {
  const simulate::Optics optics(kowa());
  const MultiFocusDictionary dict(load_dictionary(kModel), optics, {});  // zero-context: no training images needed
  Image raw(37, 29, 1);
  std::mt19937 g(3);
  for (float& v : raw.data) v = float(g() % 256) / 255.0f;
  LearnedDecoder dec;
  for (int phase = 0; phase < 4; ++phase) dec.atoms[std::size_t(phase)] = physical_decoder(dict, phase);
  for (int stride : {1, 2}) {
    EdofOptions eo;
    eo.stride = stride;
    const Image a = restore_edof(raw, dict, eo), b = restore_edof(raw, dict, eo, nullptr, &dec);
    ASSERT_EQ(a.data.size(), b.data.size());
    for (std::size_t i = 0; i < a.data.size(); ++i) ASSERT_NEAR(a.data[i], b.data[i], 1e-6) << i;
  }
  // A decoder is for the joint (blind) coder it was learned for.
  EdofOptions told;
  told.sub = 0;
  EXPECT_THROW(restore_edof(raw, dict, told, nullptr, &dec), UsageError);
  dec.atoms[1].conservativeResize(Eigen::NoChange, dec.atoms[1].cols() - 1);
  EXPECT_THROW(restore_edof(raw, dict, {}, nullptr, &dec), Error);
}

TEST(Decoder, NormalEquationsAndSolveEqualTheDenseRidgeRegression) {
  std::mt19937 g(5);
  const int n = 300, k = 12, dim = 7;
  const SparseCodes z = random_codes(n, k, 4, g);
  const Eigen::MatrixXd t = Eigen::MatrixXd::Random(dim, n), prior = Eigen::MatrixXd::Random(dim, k);
  Eigen::MatrixXd aat = Eigen::MatrixXd::Zero(k, k), tat = Eigen::MatrixXd::Zero(dim, k);
  // In two batches, as learn_decoder accumulates image by image.
  SparseCodes first = z, second = z;
  first.signals = 100;
  accumulate_decoder_normal_equations(first, t.leftCols(100), aat, tat);
  second.signals = n - 100;
  second.count.erase(second.count.begin(), second.count.begin() + 100);
  second.atom.erase(second.atom.begin(), second.atom.begin() + 100 * z.stride);
  second.coef.erase(second.coef.begin(), second.coef.begin() + 100 * z.stride);
  accumulate_decoder_normal_equations(second, t.rightCols(n - 100), aat, tat);
  const Eigen::MatrixXd a = z.dense(k);
  EXPECT_LT((aat - a * a.transpose()).norm(), 1e-10);
  EXPECT_LT((tat - t * a.transpose()).norm(), 1e-10);
  const double ridge = 0.05, lambda = ridge * (a * a.transpose()).diagonal().mean();
  const Eigen::MatrixXd want =
      (t * a.transpose() + lambda * prior) * (a * a.transpose() + lambda * Eigen::MatrixXd::Identity(k, k)).inverse();
  EXPECT_LT((solve_decoder(aat, tat, prior, ridge) - want).norm(), 1e-9 * want.norm());
  EXPECT_THROW(solve_decoder(aat, tat, prior, 0), UsageError);
}

TEST(Decoder, RecoversAnExactLinearDecoderAndKeepsThePriorWhereNothingWasSeen) {
  std::mt19937 g(9);
  const int n = 2000, k = 10, dim = 6;
  const SparseCodes z = random_codes(n, k, 3, g);
  const Eigen::MatrixXd truth = Eigen::MatrixXd::Random(dim, k), prior = Eigen::MatrixXd::Random(dim, k);
  const Eigen::MatrixXd t = truth * z.dense(k);  // targets an exact linear decoder explains
  Eigen::MatrixXd aat = Eigen::MatrixXd::Zero(k, k), tat = Eigen::MatrixXd::Zero(dim, k);
  accumulate_decoder_normal_equations(z, t, aat, tat);
  const Eigen::MatrixXd weak = solve_decoder(aat, tat, prior, 1e-10);
  EXPECT_LT((weak.leftCols(k - 1) - truth.leftCols(k - 1)).norm(), 1e-6 * truth.norm());
  // The atom no code used keeps the physical decoder's column, exactly (whatever the ridge).
  EXPECT_LT((weak.col(k - 1) - prior.col(k - 1)).norm(), 1e-12);
  // A huge ridge gives the prior back.
  EXPECT_LT((solve_decoder(aat, tat, prior, 1e8) - prior).norm(), 1e-5 * prior.norm());
}

}  // namespace phasebench::sparse
