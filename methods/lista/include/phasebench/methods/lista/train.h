#pragma once
// LISTA training (thesis Sec. 4.5.1) in LibTorch on the CPU: the network starts as T ISTA
// iterations on the multi-focus dictionary and every weight (W, each S_k, each threshold vector,
// the decoder) is trained end to end on pairs (raw 8x8 Bayer patch -> sharp 8x8x3 patch) cut from
// datasets the dataset builder made. Loss (Eq. 63-64): the mean squared error of the decoder output
// against the sharp patch minus the raw patch's per-colour DC, in the output space (RGB, or 4:2:2
// YCbCr for the FPGA form), optionally weighted to approximate the error in sRGB (PairOptions). Adam (or SGD with momentum), learning rate decayed each epoch, gradient
// norm clipped, thresholds projected back to >= 0 after every step.
//
// Deterministic for a seed (our own shuffling; LibTorch runs on one thread, where its CPU kernels are
// deterministic). Resumable: a checkpoint (weights, optimiser state, epoch,
// losses) is written atomically after every epoch and picked up when the spec is unchanged.
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "phasebench/methods/lista/network.h"
#include "phasebench/simulate/camera.h"
#include "phasebench/simulate/dataset.h"

namespace phasebench::lista {

// Training pairs: inputs (p^2 x N) and targets in the network's output space (R x N).
struct TrainingPairs {
  Eigen::MatrixXf y, target;
  Eigen::MatrixXf weight;  // R x N per-element loss weights; empty: plain MSE
  std::size_t size() const { return std::size_t(y.cols()); }
};

struct PairOptions {
  int patch = 8;
  int stride = 4;                // origins on this (even) grid
  int max_per_item = 20000;      // random subset of an item's patches (0: all)
  Output output = Output::Rgb;
  // Weight each patch's squared error by the squared slope of the sRGB curve at its per-colour DC:
  // to first order the loss is then the MSE in sRGB, the space Table 2 is scored in. Linear
  // MSE spends the network's capacity on bright patches that sRGB compresses.
  bool srgb_weight = true;
  // Also each pair transposed (x <-> y in the raw and the sharp patch). Exact for a camera whose PSFs
  // are symmetric about the diagonal (a radially symmetric pupil: rings, defocus, no astigmatism or
  // coma) and a CFA the transpose maps onto itself (RGGB, BGGR); refused otherwise. RGB output only.
  bool transpose = false;
  std::uint64_t seed = 1;
};
// Pairs from the items of one split ("train" | "test" | "all") of a built dataset (uniform, images
// or planes kinds: raw.png + aif.exr per item).
TrainingPairs pairs_from_dataset(const std::filesystem::path& dir, const std::string& split, simulate::Cfa cfa,
                                 const PairOptions& opt);
// Pairs from one in-memory capture (tests, calibration).
TrainingPairs pairs_from_capture(const Image& raw, const Image& aif, simulate::Cfa cfa, const PairOptions& opt);
void append_pairs(TrainingPairs& into, const TrainingPairs& more);
// Every pair with x and y swapped in the raw and the sharp (RGB) patch (PairOptions::transpose).
TrainingPairs transposed_pairs(const TrainingPairs& t, int patch);

struct TrainOptions {
  int epochs = 20;
  int batch = 256;
  std::string optimizer = "adam";  // adam | sgd
  double learning_rate = 2e-4;
  double decay = 0.9;              // learning rate multiplied by this after each epoch
  double clip_norm = 1.0;          // gradient norm limit (0: off)
  std::size_t max_steps = 0;       // stop after this many steps in all (0: epochs only); smoke tests
  std::uint64_t seed = 1;
  std::filesystem::path checkpoint;  // empty: no checkpoint
  std::string checkpoint_key;        // must match to resume (the spec's hash)
  bool progress = true;
};

struct TrainReport {
  std::vector<double> train_loss, val_loss;  // per epoch (val_loss[0]: before training)
  int resumed_from_epoch = 0;
  double seconds = 0;
  std::size_t steps = 0;
};

// The training graph's forward pass (LibTorch, what the gradients flow through): codes z_T (K x N)
// and decoder outputs (R x N) of the columns of y. Tests hold it against ISTA and lista_forward.
Eigen::MatrixXf torch_codes(const Network& net, const Eigen::MatrixXf& y);
Eigen::MatrixXf torch_forward(const Network& net, const Eigen::MatrixXf& y);

// Mean loss of a network over pairs (float inference).
double mean_loss(const Network& net, const TrainingPairs& pairs);

Network train_network(const Network& init, const TrainingPairs& train, const TrainingPairs& val, const TrainOptions& opt,
                      TrainReport* report = nullptr);

// The JSON spec of `phasebench train lista` (every field validated, messages naming it).
struct ListaTrainSpec {
  std::string name;
  simulate::CameraConfig camera;
  std::filesystem::path dictionary;  // sharp dictionary (default: the shipped natural-192)
  std::vector<double> psis{8};       // multi-focus sub-dictionaries the ISTA start uses
  int atoms_per_psi = 128;           // lowest-frequency atoms of the dictionary per Psi
  int layers = 4;
  Output output = Output::Rgb;
  double lambda = 0.01;
  std::vector<simulate::DatasetRef> datasets;  // built from their spec when missing
  PairOptions pairs;
  TrainOptions train;
  // A trained model to start from instead of ISTA (a name in models/lista or a folder): its layers
  // first, the layers it lacks as copies of its last one (S and threshold), so a deeper network
  // begins where a shallower one ended rather than at ISTA. Empty: the ISTA start.
  std::string init_from;
  nlohmann::json resolved;  // the spec with every default filled in
};
ListaTrainSpec parse_lista_train_spec(const nlohmann::json& j);
ListaTrainSpec load_lista_train_spec(const std::filesystem::path& file);

// Builds missing datasets, the ISTA start, trains, and writes the model to `out` (network.json and
// arrays, loss.json, loss.svg); the checkpoint lives in `work`. Returns the trained network.
Network train_lista(const ListaTrainSpec& spec, const std::filesystem::path& out, const std::filesystem::path& work,
                    TrainReport* report = nullptr);

// The start of a spec (what `train lista` begins from): the ISTA network, or init_from extended.
Network initial_network(const ListaTrainSpec& spec);
// A trained network deepened to `layers`: the added layers repeat its last S and threshold vector.
Network deepen_network(const Network& net, int layers);

}  // namespace phasebench::lista
