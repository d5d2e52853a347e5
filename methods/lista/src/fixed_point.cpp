#include "phasebench/methods/lista/fixed_point.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "phasebench/core/error.h"

namespace phasebench::lista {
using nlohmann::json;

namespace {
// Fractional bits so that `max_abs` fits a signed `bits`-bit integer; capped for all-zero tensors.
int frac_bits(double max_abs, int bits) {
  if (!(max_abs > 0)) return 24;
  const double top = std::ldexp(1.0, bits - 1) - 1;
  return std::min(24, int(std::floor(std::log2(top / max_abs))));
}
double max_abs(const Eigen::MatrixXf& m) { return m.size() ? double(m.cwiseAbs().maxCoeff()) : 0.0; }

// Rounds v / 2^shift half up (shift > 0) or scales exactly (shift <= 0); v integer-valued.
double shift_round(double v, int shift) {
  return shift > 0 ? std::floor(std::ldexp(v, -shift) + 0.5) : std::ldexp(v, -shift);
}
std::int64_t shift_round(std::int64_t v, int shift) {
  return shift > 0 ? (v + (std::int64_t(1) << (shift - 1))) >> shift : v * (std::int64_t(1) << (-shift));
}
template <class T>
T soft_int(T v, T t) { return v > t ? v - t : (v < -t ? v + t : T(0)); }

Eigen::MatrixXd quantise(const Eigen::MatrixXf& m, int frac, double top) {
  return m.cast<double>().unaryExpr([&](double v) { return std::clamp(std::round(std::ldexp(v, frac)), -top, top); });
}
}  // namespace

FixedPointNetwork::FixedPointNetwork(const Network& net, const Eigen::MatrixXf& cal, const FixedPointOptions& opt)
    : opt_(opt), output_(net.output) {
  net.check();
  if (opt.data_bits < 4 || opt.data_bits > 24) throw UsageError("fixed point: data_bits must be in [4, 24]");
  if (opt.accumulator_bits < 2 * opt.data_bits || opt.accumulator_bits > 52)
    throw UsageError("fixed point: accumulator_bits must be in [2 data_bits, 52] (exact in double)");
  if (cal.cols() == 0 || cal.rows() != net.inputs()) throw UsageError("fixed point: calibration patches must be p^2 x N, N > 0");
  max_data_ = std::ldexp(1.0, opt.data_bits - 1) - 1;
  max_acc_ = std::ldexp(1.0, opt.accumulator_bits - 1) - 1;
  const int bits = opt.data_bits;
  // Float activations on the calibration set: the range each tensor must hold.
  const Eigen::MatrixXf b = net.w * cal;
  std::vector<double> z_max;
  Eigen::MatrixXf z = b.binaryExpr(net.theta[0].replicate(1, b.cols()), [](float v, float t) { return soft(v, t); });
  z_max.push_back(max_abs(z));
  for (std::size_t l = 0; l < net.s.size(); ++l) {
    Eigen::MatrixXf n = b + net.s[l] * z;
    z = n.binaryExpr(net.theta[l + 1].replicate(1, n.cols()), [](float v, float t) { return soft(v, t); });
    z_max.push_back(max_abs(z));
  }
  const Eigen::MatrixXf x = net.decoder * z;
  frac_y_ = frac_bits(max_abs(cal), bits);
  frac_w_ = frac_bits(max_abs(net.w), bits);
  frac_b_ = frac_bits(max_abs(b), bits);
  frac_z0_ = frac_bits(z_max[0], bits);
  frac_d_ = frac_bits(max_abs(net.decoder), bits);
  frac_x_ = frac_bits(max_abs(x), bits);
  w_ = quantise(net.w, frac_w_, max_data_);
  decoder_ = quantise(net.decoder, frac_d_, max_data_);
  theta0_ = quantise(net.theta[0], frac_b_, max_data_);
  int frac_in = frac_z0_;
  for (std::size_t l = 0; l < net.s.size(); ++l) {
    Layer L;
    L.frac_s = frac_bits(max_abs(net.s[l]), bits);
    L.frac_z = frac_bits(z_max[l + 1], bits);
    L.s = quantise(net.s[l], L.frac_s, max_data_);
    L.theta = quantise(net.theta[l + 1], L.frac_s + frac_in, max_acc_);
    layers_.push_back(L);
    frac_in = L.frac_z;
  }
}

Eigen::MatrixXf FixedPointNetwork::forward(const Eigen::MatrixXf& y) const {
  long long sat = 0;
  auto clamp_count = [&](Eigen::MatrixXd& m, double top) {
    for (Eigen::Index i = 0; i < m.size(); ++i) {
      double& v = m.data()[i];
      if (v > top) v = top, ++sat;
      else if (v < -top) v = -top, ++sat;
    }
  };
  auto requant = [&](Eigen::MatrixXd& m, int shift) {
    m = m.unaryExpr([shift](double v) { return shift_round(v, shift); });
    clamp_count(m, max_data_);
  };
  Eigen::MatrixXd yq = y.cast<double>().unaryExpr([&](double v) { return std::round(std::ldexp(v, frac_y_)); });
  clamp_count(yq, max_data_);
  Eigen::MatrixXd b = w_ * yq;  // frac_w + frac_y
  clamp_count(b, max_acc_);
  requant(b, frac_w_ + frac_y_ - frac_b_);  // b_q at frac_b
  Eigen::MatrixXd z = b;
  for (Eigen::Index j = 0; j < z.cols(); ++j)
    for (Eigen::Index i = 0; i < z.rows(); ++i) z(i, j) = soft_int(z(i, j), theta0_[i]);
  requant(z, frac_b_ - frac_z0_);
  int frac_in = frac_z0_;
  for (const Layer& L : layers_) {
    const int frac_acc = L.frac_s + frac_in;
    Eigen::MatrixXd acc = b.unaryExpr([&](double v) { return shift_round(v, frac_b_ - frac_acc); });
    acc.noalias() += L.s * z;
    clamp_count(acc, max_acc_);
    for (Eigen::Index j = 0; j < acc.cols(); ++j)
      for (Eigen::Index i = 0; i < acc.rows(); ++i) acc(i, j) = soft_int(acc(i, j), L.theta[i]);
    requant(acc, frac_acc - L.frac_z);
    z.swap(acc);
    frac_in = L.frac_z;
  }
  Eigen::MatrixXd x = decoder_ * z;
  clamp_count(x, max_acc_);
  requant(x, frac_d_ + frac_in - frac_x_);
  saturated_ += sat;
  return x.unaryExpr([&](double v) { return std::ldexp(v, -frac_x_); }).cast<float>();
}

Eigen::MatrixXf FixedPointNetwork::forward_reference(const Eigen::MatrixXf& y) const {
  using I = std::int64_t;
  const I top = I(max_data_), acc_top = I(max_acc_);
  auto sat = [](I v, I t) { return std::clamp(v, -t, t); };
  auto to_int = [](const Eigen::MatrixXd& m) { return m.cast<I>().eval(); };
  const auto w = to_int(w_), d = to_int(decoder_);
  const Eigen::Index k = w.rows(), n = y.cols(), p2 = w.cols();
  Eigen::MatrixXf out(decoder_.rows(), n);
  std::vector<I> yq(static_cast<std::size_t>(p2)), b(static_cast<std::size_t>(k)), z(static_cast<std::size_t>(k)),
      acc(static_cast<std::size_t>(k));
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = 0; i < p2; ++i) yq[std::size_t(i)] = sat(I(std::llround(std::ldexp(double(y(i, j)), frac_y_))), top);
    for (Eigen::Index r = 0; r < k; ++r) {
      I s = 0;
      for (Eigen::Index i = 0; i < p2; ++i) s += w(r, i) * yq[std::size_t(i)];
      b[std::size_t(r)] = sat(shift_round(sat(s, acc_top), frac_w_ + frac_y_ - frac_b_), top);
      z[std::size_t(r)] = sat(shift_round(soft_int(b[std::size_t(r)], I(theta0_[r])), frac_b_ - frac_z0_), top);
    }
    int frac_in = frac_z0_;
    for (const Layer& L : layers_) {
      const int frac_acc = L.frac_s + frac_in;
      for (Eigen::Index r = 0; r < k; ++r) {
        I s = shift_round(b[std::size_t(r)], frac_b_ - frac_acc);
        for (Eigen::Index i = 0; i < k; ++i) s += I(L.s(r, i)) * z[std::size_t(i)];
        acc[std::size_t(r)] = sat(shift_round(soft_int(sat(s, acc_top), I(L.theta[r])), frac_acc - L.frac_z), top);
      }
      z.swap(acc);
      frac_in = L.frac_z;
    }
    for (Eigen::Index r = 0; r < decoder_.rows(); ++r) {
      I s = 0;
      for (Eigen::Index i = 0; i < k; ++i) s += d(r, i) * z[std::size_t(i)];
      out(r, j) = float(std::ldexp(double(sat(shift_round(sat(s, acc_top), frac_d_ + frac_in - frac_x_), top)), -frac_x_));
    }
  }
  return out;
}

json FixedPointNetwork::describe() const {
  json layers = json::array();
  for (const Layer& L : layers_) layers.push_back({{"frac_s", L.frac_s}, {"frac_z", L.frac_z}});
  return {{"data_bits", opt_.data_bits},     {"accumulator_bits", opt_.accumulator_bits},
          {"frac_y", frac_y_},                {"frac_w", frac_w_},
          {"frac_b", frac_b_},                {"frac_z1", frac_z0_},
          {"frac_decoder", frac_d_},          {"frac_out", frac_x_},
          {"middle_and_final_layers", layers}, {"saturations", saturations()}};
}

}  // namespace phasebench::lista
