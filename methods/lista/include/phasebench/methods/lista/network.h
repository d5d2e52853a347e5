#pragma once
// LISTA (thesis Sec. 4.5, Fig. 41; Gregor and LeCun 2010): T iterations of ISTA on the multi-focus
// Bayer dictionary Q = B D_Psi, unrolled into a feed-forward network and then trained end to end.
//
// ISTA for min_z 1/2 ||y - Q z||^2 + lambda ||z||_1, started at z = 0:
//   z <- soft(z + Q^T (y - Q z) / L, lambda / L) = soft(W y + S z, theta),
//   W = Q^T / L, S = I - Q^T Q / L, theta = lambda / L, L = ||Q||_2^2.
// The network: an initial layer z_1 = soft(W y, theta_1), T - 2 middle layers and a final layer
// z_{k+1} = soft(W y + S_k z_k, theta_{k+1}) (one S and one threshold vector per layer, W shared),
// then the decoder x = D z: the sharp patch (RGB, or the FPGA's 4:2:2 YCbCr) minus the raw patch's
// per-colour DC. Untrained, it is exactly T ISTA iterations (tests).
//
// Inputs are raw 8x8 mosaic patches whose top-left pixel has CFA phase 0, per-colour DC removed
// (the layout of sparse/patches.h: v[y * 8 + x]); outputs follow the channel-major patch layout.
#include <Eigen/Dense>
#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "phasebench/methods/sparse/multifocus.h"

namespace phasebench::lista {

enum class Output { Rgb, YCbCr422 };
std::string to_string(Output o);
Output parse_output(const std::string& s);  // "rgb" | "ycbcr422"; anything else a UsageError

// The ISTA problem a network starts from.
struct IstaDictionary {
  Eigen::MatrixXd q;        // p^2 x K, unit columns: Bayer-sampled, blurred, DC-free atoms (phase 0)
  Eigen::MatrixXd decoder;  // 3 p^2 x K: the sharp RGB patch one unit of each coefficient stands for
  double lipschitz = 1;     // L = ||Q||_2^2
  double lambda = 0.01;
  int patch = 8;
};

// From a multi-focus dictionary: sub = -1 all its sub-dictionaries side by side (blind), k one alone.
IstaDictionary ista_dictionary(const sparse::MultiFocusDictionary& mf, int sub, double lambda);

// Plain ISTA, written from its definition (the reference for tests): codes of every column of y.
Eigen::MatrixXd ista_codes(const IstaDictionary& d, const Eigen::MatrixXd& y, int iterations);

struct Network {
  int patch = 8;
  Output output = Output::Rgb;
  Eigen::MatrixXf w;                // K x p^2
  std::vector<Eigen::MatrixXf> s;   // T - 1 matrices K x K
  std::vector<Eigen::VectorXf> theta;  // T vectors of K, >= 0
  Eigen::MatrixXf decoder;          // R x K, R = 3 p^2 (RGB) or 2 p^2 (4:2:2)
  nlohmann::json provenance;        // camera, CFA, dictionary, Psi values, training
  int layers() const { return static_cast<int>(theta.size()); }
  int code_size() const { return static_cast<int>(w.rows()); }
  int inputs() const { return static_cast<int>(w.cols()); }
  int outputs() const { return static_cast<int>(decoder.rows()); }
  void check() const;  // shapes and finite, non-negative thresholds; UsageError naming the part
};

// T layers initialised as T ISTA iterations.
Network network_from_ista(const IstaDictionary& d, int layers, Output output);

// Soft threshold sign(x) max(|x| - t, 0), written branch-free (x minus x clamped to [-t, t]) so the
// compiler vectorises it; exact for t >= 0.
inline float soft(float x, float t) { return x - std::min(std::max(x, -t), t); }

// Codes z_T of the columns of y (p^2 x N), by batched GEMMs; parallel, thread-count independent.
Eigen::MatrixXf lista_codes(const Network& net, const Eigen::MatrixXf& y);
// Decoder output D z_T (R x N).
Eigen::MatrixXf lista_forward(const Network& net, const Eigen::MatrixXf& y);

// 4:2:2 YCbCr (BT.601 matrix, no offsets: the patches are DC-free) of an RGB patch: 64 luma, then
// 16 Cb and 16 Cr ... laid out as Y (p x p), Cb (p x p/2), Cr (p x p/2), chroma the mean of each
// horizontal pixel pair. rgb_to_ycbcr422 is (2 p^2) x (3 p^2); ycbcr422_to_rgb repeats chroma and
// inverts the colour matrix, (3 p^2) x (2 p^2).
Eigen::MatrixXd rgb_to_ycbcr422(int patch);
Eigen::MatrixXd ycbcr422_to_rgb(int patch);

// models/lista/<name>/: network.json (shapes, provenance, SHA-256 of each array) + w.npy, s.npy
// (T-1 x K x K), theta.npy (T x K), decoder.npy; float32. Loading checks hashes and shapes.
void save_network(const Network& net, const std::filesystem::path& dir);
Network load_network(const std::filesystem::path& dir);
// $PHASEBENCH_MODELS/lista, else the source tree's models/lista.
std::filesystem::path default_models_dir();

}  // namespace phasebench::lista
