#include "phasebench/methods/lista/network.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "phasebench/core/atomic_file.h"
#include "phasebench/core/error.h"
#include "phasebench/core/json_fields.h"
#include "phasebench/core/npy.h"
#include "phasebench/core/paths.h"
#include "phasebench/core/sha256.h"

namespace phasebench::lista {
namespace fs = std::filesystem;
using nlohmann::json;

std::string to_string(Output o) { return o == Output::Rgb ? "rgb" : "ycbcr422"; }
Output parse_output(const std::string& s) {
  if (s == "rgb") return Output::Rgb;
  if (s == "ycbcr422") return Output::YCbCr422;
  throw UsageError("output: expected rgb or ycbcr422, got \"" + s + "\"");
}

IstaDictionary ista_dictionary(const sparse::MultiFocusDictionary& mf, int sub, double lambda) {
  if (sub >= static_cast<int>(mf.psis().size())) throw UsageError("LISTA: sub-dictionary index out of range");
  if (!(lambda >= 0) || !std::isfinite(lambda)) throw UsageError("lambda: must be a finite number >= 0");
  const auto& coder = sub < 0 ? mf.joint(0) : mf.sub(sub, 0);
  IstaDictionary d;
  d.patch = mf.patch();
  d.q = coder.omp->dictionary();
  d.decoder.resize(mf.sharp().atoms.rows(), d.q.cols());
  for (Eigen::Index k = 0; k < d.q.cols(); ++k) {
    const auto& c = coder.columns[std::size_t(k)];
    d.decoder.col(k) = mf.sharp().atoms.col(c.atom) / c.norm;
  }
  // ||Q||_2^2 = largest eigenvalue of Q Q^T (p^2 x p^2: smaller than Q^T Q).
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(d.q * d.q.transpose(), Eigen::EigenvaluesOnly);
  d.lipschitz = eig.eigenvalues().maxCoeff();
  d.lambda = lambda;
  return d;
}

Eigen::MatrixXd ista_codes(const IstaDictionary& d, const Eigen::MatrixXd& y, int iterations) {
  const double t = d.lambda / d.lipschitz;
  Eigen::MatrixXd z = Eigen::MatrixXd::Zero(d.q.cols(), y.cols());
  for (int it = 0; it < iterations; ++it) {
    const Eigen::MatrixXd r = y - d.q * z;  // residual
    z += d.q.transpose() * r / d.lipschitz;  // gradient step
    z = z.unaryExpr([t](double v) { return v > t ? v - t : (v < -t ? v + t : 0.0); });
  }
  return z;
}

Network network_from_ista(const IstaDictionary& d, int layers, Output output) {
  if (layers < 1) throw UsageError("layers: must be >= 1");
  Network n;
  n.patch = d.patch;
  n.output = output;
  const Eigen::Index k = d.q.cols();
  n.w = (d.q.transpose() / d.lipschitz).cast<float>();
  const Eigen::MatrixXd s = Eigen::MatrixXd::Identity(k, k) - d.q.transpose() * d.q / d.lipschitz;
  for (int l = 1; l < layers; ++l) n.s.push_back(s.cast<float>());
  for (int l = 0; l < layers; ++l) n.theta.push_back(Eigen::VectorXf::Constant(k, float(d.lambda / d.lipschitz)));
  if (output == Output::Rgb)
    n.decoder = d.decoder.cast<float>();
  else
    n.decoder = (rgb_to_ycbcr422(d.patch) * d.decoder).cast<float>();
  n.provenance = {{"init", "ISTA"}, {"lambda", d.lambda}, {"lipschitz", d.lipschitz}};
  return n;
}

void Network::check() const {
  const int p2 = patch * patch;
  auto bad = [](const std::string& what) { return UsageError("LISTA network: " + what); };
  if (w.cols() != p2) throw bad("w must have patch^2 = " + std::to_string(p2) + " columns");
  if (theta.empty()) throw bad("no layers");
  if (s.size() + 1 != theta.size()) throw bad("expected T - 1 S matrices for T thresholds");
  for (std::size_t l = 0; l < s.size(); ++l)
    if (s[l].rows() != w.rows() || s[l].cols() != w.rows()) throw bad("s[" + std::to_string(l) + "] must be K x K");
  for (std::size_t l = 0; l < theta.size(); ++l) {
    if (theta[l].size() != w.rows()) throw bad("theta[" + std::to_string(l) + "] must have K entries");
    if (!theta[l].allFinite() || theta[l].minCoeff() < 0) throw bad("theta[" + std::to_string(l) + "] must be finite and >= 0");
  }
  const int r = output == Output::Rgb ? 3 * p2 : 2 * p2;
  if (decoder.rows() != r || decoder.cols() != w.rows())
    throw bad("decoder must be " + std::to_string(r) + " x K for output " + to_string(output));
  if (!w.allFinite() || !decoder.allFinite()) throw bad("non-finite weights");
  for (const auto& m : s)
    if (!m.allFinite()) throw bad("non-finite weights in s");
}

namespace {
// z = soft(a + b, t) column by column, in one pass (a may alias z).
void add_shrink(Eigen::MatrixXf& z, const Eigen::MatrixXf& a, const Eigen::MatrixXf* b, const Eigen::VectorXf& t) {
  const Eigen::Index n = a.cols(), k = a.rows();
  for (Eigen::Index j = 0; j < n; ++j) {
    const float* pa = a.col(j).data();
    const float* pb = b ? b->col(j).data() : nullptr;
    float* pz = z.col(j).data();
    for (Eigen::Index i = 0; i < k; ++i) pz[i] = soft(pb ? pa[i] + pb[i] : pa[i], t[i]);
  }
}

// One block of patches, small enough that every intermediate stays in cache.
void forward_block(const Network& net, const Eigen::Ref<const Eigen::MatrixXf>& y, Eigen::MatrixXf& b, Eigen::MatrixXf& z,
                   Eigen::MatrixXf& tmp) {
  b.noalias() = net.w * y;  // W y, shared by every layer
  z.resize(b.rows(), b.cols());
  add_shrink(z, b, nullptr, net.theta[0]);
  for (std::size_t l = 0; l < net.s.size(); ++l) {
    tmp.noalias() = net.s[l] * z;
    add_shrink(z, tmp, &b, net.theta[l + 1]);
  }
}
constexpr Eigen::Index kBlock = 2048;
}  // namespace

Eigen::MatrixXf lista_codes(const Network& net, const Eigen::MatrixXf& y) {
  if (y.rows() != net.inputs()) throw UsageError("LISTA: input patches must have patch^2 rows");
  Eigen::MatrixXf out(net.code_size(), y.cols()), b, z, tmp;
  for (Eigen::Index c = 0; c < y.cols(); c += kBlock) {
    const Eigen::Index n = std::min(kBlock, y.cols() - c);
    forward_block(net, y.middleCols(c, n), b, z, tmp);
    out.middleCols(c, n) = z;
  }
  return out;
}

Eigen::MatrixXf lista_forward(const Network& net, const Eigen::MatrixXf& y) {
  if (y.rows() != net.inputs()) throw UsageError("LISTA: input patches must have patch^2 rows");
  Eigen::MatrixXf x(net.outputs(), y.cols()), b, z, tmp;
  for (Eigen::Index c = 0; c < y.cols(); c += kBlock) {
    const Eigen::Index n = std::min(kBlock, y.cols() - c);
    forward_block(net, y.middleCols(c, n), b, z, tmp);
    x.middleCols(c, n).noalias() = net.decoder * z;
  }
  return x;
}

Eigen::MatrixXd rgb_to_ycbcr422(int p) {
  const double m[3][3] = {{0.299, 0.587, 0.114}, {-0.168736, -0.331264, 0.5}, {0.5, -0.418688, -0.081312}};
  const int p2 = p * p, h = p / 2;
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(2 * p2, 3 * p2);
  for (int y = 0; y < p; ++y)
    for (int x = 0; x < p; ++x)
      for (int c = 0; c < 3; ++c) {
        a(y * p + x, c * p2 + y * p + x) = m[0][c];
        for (int k = 1; k <= 2; ++k)  // chroma of the pair (x/2): half of each pixel
          a(p2 + (k - 1) * p * h + y * h + x / 2, c * p2 + y * p + x) += 0.5 * m[k][c];
      }
  return a;
}

Eigen::MatrixXd ycbcr422_to_rgb(int p) {
  const double inv[3][3] = {{1.0, 0.0, 1.402}, {1.0, -0.344136, -0.714136}, {1.0, 1.772, 0.0}};
  const int p2 = p * p, h = p / 2;
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(3 * p2, 2 * p2);
  for (int y = 0; y < p; ++y)
    for (int x = 0; x < p; ++x)
      for (int c = 0; c < 3; ++c) {
        a(c * p2 + y * p + x, y * p + x) = inv[c][0];
        a(c * p2 + y * p + x, p2 + y * h + x / 2) = inv[c][1];
        a(c * p2 + y * p + x, p2 + p * h + y * h + x / 2) = inv[c][2];
      }
  return a;
}

namespace {
NpyArray to_npy(const Eigen::MatrixXf& m) {  // row-major [rows, cols]
  std::vector<float> v(std::size_t(m.size()));
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) v[std::size_t(i * m.cols() + j)] = m(i, j);
  return make_npy(NpyType::F32, {m.rows(), m.cols()}, v);
}
Eigen::MatrixXf from_npy(const NpyArray& a, std::int64_t offset, std::int64_t rows, std::int64_t cols) {
  Eigen::MatrixXf m(rows, cols);
  for (std::int64_t i = 0; i < rows; ++i)
    for (std::int64_t j = 0; j < cols; ++j) m(i, j) = a.as<float>()[offset + i * cols + j];
  return m;
}
}  // namespace

void save_network(const Network& net, const fs::path& dir) {
  net.check();
  fs::create_directories(dir);
  const Eigen::Index k = net.code_size();
  write_npy(dir / "w.npy", to_npy(net.w));
  std::vector<float> s;
  for (const auto& m : net.s)
    for (Eigen::Index i = 0; i < k; ++i)
      for (Eigen::Index j = 0; j < k; ++j) s.push_back(m(i, j));
  write_npy(dir / "s.npy", make_npy(NpyType::F32, {std::int64_t(net.s.size()), k, k}, s));
  Eigen::MatrixXf th(net.layers(), k);
  for (int l = 0; l < net.layers(); ++l) th.row(l) = net.theta[std::size_t(l)].transpose();
  write_npy(dir / "theta.npy", to_npy(th));
  write_npy(dir / "decoder.npy", to_npy(net.decoder));
  json j = net.provenance;
  j["schema"] = "phasebench.lista/1";
  j["patch"] = net.patch;
  j["layers"] = net.layers();
  j["code_size"] = k;
  j["output"] = to_string(net.output);
  j["layout"] = "w [K, p^2]; s [T-1, K, K]; theta [T, K]; decoder [R, K]; float32, row-major; input: raw patch "
                "(CFA phase 0, per-colour DC removed), v[y*p + x]; output: sharp patch minus that DC, "
                "(c*p + y)*p + x (rgb) or Y, Cb, Cr planes (ycbcr422)";
  for (const char* f : {"w", "s", "theta", "decoder"}) j["sha256"][f] = sha256_file(dir / (std::string(f) + ".npy"));
  write_text_atomic(dir / "network.json", j.dump(1) + "\n");
}

Network load_network(const fs::path& dir) {
  const fs::path meta = dir / "network.json";
  if (!fs::exists(meta))
    throw UsageError("LISTA model " + dir.string() + ": no network.json (train one with `phasebench train lista`)");
  const json j = load_json_file(meta.string());  // a corrupt file is named, not a raw parser message
  Network n;
  try {
    n.patch = j.at("patch").get<int>();
    n.output = parse_output(j.at("output").get<std::string>());
    const int layers = j.at("layers").get<int>();
    const std::int64_t k = j.at("code_size").get<int>();
    for (const char* f : {"w", "s", "theta", "decoder"}) {
      const fs::path a = dir / (std::string(f) + ".npy");
      if (!fs::exists(a)) throw UsageError("LISTA model " + dir.string() + ": missing " + a.filename().string());
      if (j.at("sha256").at(f).get<std::string>() != sha256_file(a))
        throw UsageError("LISTA model " + dir.string() + ": " + a.filename().string() + " does not match its SHA-256 in network.json");
    }
    const int p2 = n.patch * n.patch, r = n.output == Output::Rgb ? 3 * p2 : 2 * p2;
    auto read = [&](const char* f, std::vector<std::int64_t> shape) {
      NpyArray a = read_npy(dir / (std::string(f) + ".npy"));
      if (a.type != NpyType::F32 || a.shape != shape)
        throw UsageError("LISTA model " + dir.string() + ": " + f + ".npy has the wrong type or shape");
      return a;
    };
    n.w = from_npy(read("w", {k, p2}), 0, k, p2);
    const NpyArray s = read("s", {layers - 1, k, k});
    for (int l = 0; l + 1 < layers; ++l) n.s.push_back(from_npy(s, l * k * k, k, k));
    const Eigen::MatrixXf th = from_npy(read("theta", {layers, k}), 0, layers, k);
    for (int l = 0; l < layers; ++l) n.theta.push_back(th.row(l).transpose());
    n.decoder = from_npy(read("decoder", {r, k}), 0, r, k);
  } catch (const json::exception& e) {
    throw UsageError("LISTA model " + meta.string() + ": " + e.what());
  }
  n.provenance = j;
  n.check();
  return n;
}

fs::path default_models_dir() { return models_dir() / "lista"; }

}  // namespace phasebench::lista
