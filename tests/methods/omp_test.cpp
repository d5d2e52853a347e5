#include "phasebench/methods/sparse/omp.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "phasebench/core/error.h"
#include "phasebench/core/image_io.h"
#include "phasebench/methods/sparse/patches.h"

namespace phasebench::sparse {
namespace {

Eigen::MatrixXd random_signals(int n, int count, unsigned seed) {
  std::mt19937_64 g(seed);
  std::normal_distribution<double> nd;
  Eigen::MatrixXd x(n, count);
  for (int j = 0; j < count; ++j)
    for (int i = 0; i < n; ++i) x(i, j) = nd(g);
  return x;
}

Eigen::MatrixXd random_dictionary(int n, int k, unsigned seed) {
  Eigen::MatrixXd d = random_signals(n, k, seed);
  normalise_columns(d);
  return d;
}

// Batch-OMP against the Fig. 19 reference, signal by signal: same atoms in the same order, same
// coefficients and residuals to 1e-9.
void expect_matches_plain(const Eigen::MatrixXd& d, const Eigen::MatrixXd& x, const OmpOptions& opt) {
  const SparseCodes z = BatchOmp(d).encode(x, opt);
  ASSERT_EQ(z.signals, x.cols());
  for (int i = 0; i < z.signals; ++i) {
    const PlainOmpResult r = plain_omp(d, x.col(i), opt);
    ASSERT_EQ(z.count[i], static_cast<int>(r.atoms.size())) << "signal " << i;
    for (int j = 0; j < z.count[i]; ++j) {
      EXPECT_EQ(z.atom[std::size_t(i) * z.stride + j], r.atoms[j]) << "signal " << i << " step " << j;
      EXPECT_NEAR(z.coef[std::size_t(i) * z.stride + j], r.coefs[j], 1e-9) << "signal " << i;
    }
    EXPECT_NEAR(z.residual_sq[i], r.residual_sq, 1e-9 * std::max(1.0, x.col(i).squaredNorm()));
  }
}

TEST(BatchOmp, MatchesPlainOmpOnRandomSignals) {
  const Eigen::MatrixXd d = random_dictionary(64, 192, 1);
  const Eigen::MatrixXd x = random_signals(64, 200, 2);
  OmpOptions opt;
  opt.max_atoms = 8;
  expect_matches_plain(d, x, opt);
  opt.max_atoms = 32;
  opt.target_error_sq = 20.0;  // error-limited: stops between 1 and 32 atoms
  expect_matches_plain(d, x, opt);
}

TEST(BatchOmp, OddAtomCountsAndExactTiesPickTheFirstAtomLikeTheReference) {
  // The pursuit's correlation update and argmax work on blocks of 8 atoms with a scalar tail: atom
  // counts around the block edge, and exact ties (two orthogonal basis atoms equally correlated)
  // placed in different lanes, in one block, and across the block and the tail.
  for (int k : {7, 9, 15, 203}) {
    const Eigen::MatrixXd d = random_dictionary(24, k, 20 + unsigned(k));
    OmpOptions opt;
    opt.max_atoms = 6;
    expect_matches_plain(d, random_signals(24, 40, 30 + unsigned(k)), opt);
  }
  const int dim = 24, k = 203;
  for (auto [lo, hi] : {std::pair{3, 10}, {2, 6}, {5, 201}, {196, 200}}) {
    Eigen::MatrixXd d = random_dictionary(dim, k, 41);
    d.col(lo).setZero();
    d.col(hi).setZero();
    d(0, lo) = 1;  // e_0 and e_1: orthogonal unit atoms
    d(1, hi) = 1;
    Eigen::VectorXd x = Eigen::VectorXd::Zero(dim);
    x[0] = x[1] = 1;  // |<x, e_0>| = |<x, e_1>| = 1 exactly
    // Every other atom orthogonal to x, so the tie is the maximum.
    for (int j = 0; j < k; ++j)
      if (j != lo && j != hi) {
        d(0, j) = 0.3 * d(0, j);
        d(1, j) = -d(0, j);
        d.col(j).normalize();
      }
    OmpOptions opt;
    opt.max_atoms = 2;
    const SparseCodes z = BatchOmp(d).encode(x, opt);
    ASSERT_EQ(z.count[0], 2) << lo << "," << hi;
    EXPECT_EQ(z.atom[0], lo) << "tie between atoms " << lo << " and " << hi;
    EXPECT_EQ(z.atom[1], hi);
    EXPECT_NEAR(z.coef[0], 1.0, 1e-12);
    EXPECT_NEAR(z.residual_sq[0], 0.0, 1e-20);
    const PlainOmpResult r = plain_omp(d, x, opt);
    ASSERT_EQ(r.atoms.size(), 2u);
    EXPECT_EQ(r.atoms[0], lo);
  }
}

TEST(BatchOmp, MatchesPlainOmpOnRealPatches) {
  // Atoms and signals are DC-free 8x8x3 patches of two different natural images.
  const Image a = read_linear_rgb(std::string(PHASEBENCH_SHARED_DATA) + "/natural/astronaut.png");
  const Image b = read_linear_rgb(std::string(PHASEBENCH_SHARED_DATA) + "/kodak/kodim07.png");
  Eigen::MatrixXd d = extract_patches(a, patch_grid(a.width, a.height, 8, 37), 8);
  remove_channel_dc(d, 3);
  std::vector<int> keep;
  for (int j = 0; j < d.cols() && keep.size() < 192; ++j)
    if (d.col(j).norm() > 1e-3) keep.push_back(j);
  Eigen::MatrixXd dk(d.rows(), keep.size());
  for (std::size_t j = 0; j < keep.size(); ++j) dk.col(j) = d.col(keep[j]);
  normalise_columns(dk);
  Eigen::MatrixXd x = extract_patches(b, patch_grid(b.width, b.height, 8, 53), 8);
  remove_channel_dc(x, 3);
  OmpOptions opt;
  opt.max_atoms = 8;
  expect_matches_plain(dk, x.leftCols(150), opt);
  opt.target_error_sq = 1e-3;
  opt.max_atoms = 32;
  expect_matches_plain(dk, x.leftCols(150), opt);
}

TEST(BatchOmp, RecoversAnExactSparseCombination) {
  const Eigen::MatrixXd d = random_dictionary(64, 192, 3);
  const Eigen::VectorXd x = 2.0 * d.col(5) - 1.5 * d.col(77) + 0.7 * d.col(150);
  OmpOptions opt;
  opt.max_atoms = 8;
  opt.target_error_sq = 1e-20;
  const SparseCodes z = BatchOmp(d).encode(x, opt);
  ASSERT_EQ(z.count[0], 3);
  const Eigen::MatrixXd dense = z.dense(192);
  EXPECT_NEAR(dense(5, 0), 2.0, 1e-10);
  EXPECT_NEAR(dense(77, 0), -1.5, 1e-10);
  EXPECT_NEAR(dense(150, 0), 0.7, 1e-10);
  EXPECT_LT(z.residual_sq[0], 1e-20);
}

TEST(BatchOmp, FlatAndZeroSignalsGiveEmptyCodes) {
  const Eigen::MatrixXd d = random_dictionary(16, 32, 4);
  Eigen::MatrixXd x = Eigen::MatrixXd::Zero(16, 2);
  x(0, 1) = 1e-300;  // denormal-scale signal
  OmpOptions opt;
  const SparseCodes z = BatchOmp(d).encode(x, opt);
  EXPECT_EQ(z.count[0], 0);
  EXPECT_EQ(z.residual_sq[0], 0.0);
  for (double c : z.coef) EXPECT_TRUE(std::isfinite(c));
}

TEST(BatchOmp, DependentAtomsStopThePursuitAndNoAtomRepeats) {
  Eigen::MatrixXd d = random_dictionary(8, 12, 5);
  d.col(3) = d.col(1);  // an exact duplicate
  d.col(7) = (d.col(1) + 1e-13 * d.col(2)).normalized();  // nearly collinear
  const Eigen::MatrixXd x = random_signals(8, 50, 6);
  OmpOptions opt;
  opt.max_atoms = 12;  // more atoms than independent directions
  const SparseCodes z = BatchOmp(d).encode(x, opt);
  for (int i = 0; i < z.signals; ++i) {
    EXPECT_LE(z.count[i], 8) << "more atoms than the dimension";
    std::vector<int> seen(12, 0);
    for (int j = 0; j < z.count[i]; ++j) {
      const int a = z.atom[std::size_t(i) * z.stride + j];
      EXPECT_EQ(seen[a]++, 0) << "atom picked twice";
      EXPECT_TRUE(std::isfinite(z.coef[std::size_t(i) * z.stride + j]));
    }
    const bool dup1 = seen[1] + seen[3] + seen[7] > 1;
    EXPECT_FALSE(dup1) << "two copies of one direction";
    EXPECT_TRUE(std::isfinite(z.residual_sq[i]));
  }
}

TEST(BatchOmp, RejectsNonUnitAtomsNamingThem) {
  Eigen::MatrixXd d = random_dictionary(8, 4, 7);
  d.col(2) *= 1.1;
  try {
    BatchOmp b(d);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("atom 2"), std::string::npos) << e.what();
  }
  Eigen::MatrixXd z = Eigen::MatrixXd::Zero(8, 2);
  EXPECT_THROW(normalise_columns(z), Error);
}

TEST(BatchOmp, SameResultForOneAndManyBlocksOfSignals) {
  const Eigen::MatrixXd d = random_dictionary(32, 64, 8);
  const Eigen::MatrixXd x = random_signals(32, 9000, 9);  // 36 blocks of 256 signals, the last one short
  OmpOptions opt;
  opt.max_atoms = 5;
  opt.target_error_sq = 16.0;  // ||x||^2 ~ 32: each signal's own norm decides where its pursuit stops
  const SparseCodes all = BatchOmp(d).encode(x, opt);
  const SparseCodes tail = BatchOmp(d).encode(x.rightCols(10), opt);
  int stopped_early = 0;
  for (int i = 0; i < 10; ++i) stopped_early += tail.count[i] < opt.max_atoms;
  EXPECT_GT(stopped_early, 0) << "the error target must end some pursuits";
  EXPECT_LT(stopped_early, 10);
  for (int i = 0; i < 10; ++i) {
    const int k = 8990 + i;
    ASSERT_EQ(all.count[k], tail.count[i]);
    EXPECT_EQ(all.residual_sq[k], tail.residual_sq[i]);
    for (int j = 0; j < tail.count[i]; ++j)
      EXPECT_EQ(all.coef[std::size_t(k) * all.stride + j], tail.coef[std::size_t(i) * tail.stride + j]);
  }
}

}  // namespace
}  // namespace phasebench::sparse
