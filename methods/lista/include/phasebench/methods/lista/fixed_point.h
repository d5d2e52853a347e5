#pragma once
// The FPGA's arithmetic (thesis Sec. 4.5.2), emulated: 16-bit signed data and weights, products
// summed in 48-bit accumulators, and a power-of-two scale (fractional bits) per tensor chosen on
// calibration patches so that the largest value seen fits. Each layer:
//   acc = S_q z_q + (b_q aligned to the accumulator's scale)   (48-bit, saturating)
//   acc = soft(acc, theta_q)                                     (threshold at the accumulator's scale)
//   z_q = saturate16(round(acc / 2^shift))                        (the next layer's format)
// with b_q = saturate16(round(W_q y_q / 2^shift)) stored once, and the decoder likewise.
//
// forward() runs it in double-precision GEMMs: every product of two 16-bit integers is below 2^30 and
// every sum of at most a few thousand of them below 2^53, so double arithmetic is exact integer
// arithmetic here in any summation order; forward_reference() is the same in int64 loops (tests
// check the two agree bit for bit).
#include <Eigen/Dense>
#include <atomic>
#include <nlohmann/json.hpp>
#include <vector>

#include "phasebench/methods/lista/network.h"

namespace phasebench::lista {

struct FixedPointOptions {
  int data_bits = 16;
  int accumulator_bits = 48;
};

class FixedPointNetwork {
 public:
  // `calibration`: raw patches (p^2 x N) like those it will see; their float activations set the scales.
  FixedPointNetwork(const Network& net, const Eigen::MatrixXf& calibration, const FixedPointOptions& opt = {});
  Eigen::MatrixXf forward(const Eigen::MatrixXf& y) const;
  Eigen::MatrixXf forward_reference(const Eigen::MatrixXf& y) const;
  // Fractional bits of every tensor, and how many values saturated so far.
  nlohmann::json describe() const;
  long long saturations() const { return saturated_.load(); }

 private:
  struct Layer {
    Eigen::MatrixXd s;   // integer-valued, frac_s
    Eigen::VectorXd theta;  // at the accumulator's frac (frac_s + frac_z_in)
    int frac_s = 0, frac_z = 0;  // frac_z: this layer's output
  };
  FixedPointOptions opt_;
  Output output_;
  Eigen::MatrixXd w_, decoder_;
  Eigen::VectorXd theta0_;  // first layer, at frac_b
  std::vector<Layer> layers_;
  int frac_y_ = 0, frac_w_ = 0, frac_b_ = 0, frac_z0_ = 0, frac_d_ = 0, frac_x_ = 0;
  double max_data_ = 0, max_acc_ = 0;
  mutable std::atomic<long long> saturated_{0};
};

}  // namespace phasebench::lista
