#pragma once
// Orthogonal matching pursuit (thesis Fig. 19, Eq. 26-27) in the Batch-OMP form of Rubinstein,
// Zibulevsky and Elad (2008): the Gram matrix G = D^T D and the correlations D^T X are computed once
// by a matrix product, and each signal's pursuit then touches only G, with a progressive Cholesky
// factorisation of G_II. Stops at a sparsity limit, at an error target, or when the next atom is
// (numerically) a combination of those already chosen.
#include <Eigen/Dense>
#include <cstdint>
#include <vector>

namespace phasebench::sparse {

struct OmpOptions {
  int max_atoms = 8;             // sparsity limit L
  double target_error_sq = 0;    // stop once ||x - D z||^2 <= this (0: sparsity-limited only)
  double pivot_tolerance = 1e-12;  // stop when the new Cholesky pivot 1 - w^T w falls to this
};

// The codes of N signals, at most `stride` atoms each: signal i uses atom[i*stride + j] with
// coefficient coef[i*stride + j] for j < count[i], in the order they were chosen.
struct SparseCodes {
  int signals = 0, stride = 0;
  std::vector<std::int32_t> count;
  std::vector<std::int32_t> atom;
  std::vector<double> coef;
  std::vector<double> residual_sq;  // ||x - D z||^2 per signal
  // Dense K x N coefficients (tests, small problems).
  Eigen::MatrixXd dense(int atoms) const;
  double mean_count() const;
};

class BatchOmp {
 public:
  // Columns of `dictionary` are atoms; each must have unit norm within 1e-6 (checked, naming the atom).
  explicit BatchOmp(Eigen::MatrixXd dictionary);
  const Eigen::MatrixXd& dictionary() const { return d_; }
  const Eigen::MatrixXd& gram() const { return g_; }
  int atoms() const { return static_cast<int>(d_.cols()); }
  int dim() const { return static_cast<int>(d_.rows()); }

  // Codes every column of X (dim x N). Parallel over signals; the result does not depend on the
  // thread count. Zero (or all-zero-correlation) signals get an empty code.
  SparseCodes encode(const Eigen::MatrixXd& x, const OmpOptions& opt) const;

 private:
  Eigen::MatrixXd d_, dt_, g_;  // dt_ = D^T stored explicitly: a plain (not transposed) GEMM operand
};

// OMP written straight from Fig. 19: at each step pick the atom most correlated with the residual,
// solve the least-squares problem on the chosen atoms afresh (QR), update the residual. Slow; the
// reference for tests.
struct PlainOmpResult {
  std::vector<int> atoms;
  std::vector<double> coefs;
  double residual_sq = 0;
};
PlainOmpResult plain_omp(const Eigen::MatrixXd& dictionary, const Eigen::VectorXd& x, const OmpOptions& opt);

// Normalises each column to unit norm; throws naming the first zero column.
void normalise_columns(Eigen::MatrixXd& d);

}  // namespace phasebench::sparse
