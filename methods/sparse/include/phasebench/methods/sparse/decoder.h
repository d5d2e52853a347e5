#pragma once
// A learned decoder for blind sparse EDOF (our addition; the thesis decodes with the sharp atoms).
// restore_edof turns a code a over the multi-focus dictionary into a sharp patch D (a / s); the
// learned decoder replaces D / s by D_dec, the ridge regression of sharp training patches on the
// codes OMP finds for their simulated raw patches (the camera's blur, mosaic, noise and
// quantisation), pulled toward the physical decoder D0 = D / s:
//   D_dec = (T A^T + lambda D0) (A A^T + lambda I)^-1,
// T the sharp patches less their raw patch's per-colour DC (what restore_edof adds back), A the codes.
// It learns what the blurred-atom model misses: light from outside the patch, detail the blur
// erased, the pursuit's own bias under noise. Trained on the dictionary's own training images
// (never Kodak) at every Psi of DecoderTraining::psis, one decoder per CFA phase.
#include <Eigen/Dense>
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "phasebench/methods/sparse/edof.h"
#include "phasebench/methods/sparse/multifocus.h"
#include "phasebench/methods/sparse/omp.h"

namespace phasebench::sparse {

constexpr const char* kDecoderCacheVersion = "phasebench.edof-decoder/1";

struct DecoderTraining {
  std::vector<double> psis{0, 1, 2, 3, 4, 5, 6, 7, 8};  // blind: the whole range the dictionary covers
  int samples = 40000;     // patches per Psi, over the training images
  double ridge = 1e-3;     // lambda relative to the mean diagonal of A A^T
  std::uint64_t seed = 7;  // patch positions and sensor noise
  int holdout = 0;         // leave the last N training images out (to choose the ridge on them)
};

struct LearnedDecoder {
  std::array<Eigen::MatrixXd, 4> atoms;  // per CFA phase (x0 % 2 + 2 (y0 % 2)): (3 p^2) x columns of joint(phase)
};

// Normal equations of the regression, accumulated over batches: aat += A A^T, tat += T A^T
// (A the sparse codes as columns, T the targets, one column per signal).
void accumulate_decoder_normal_equations(const SparseCodes& z, const Eigen::MatrixXd& targets, Eigen::MatrixXd& aat,
                                         Eigen::MatrixXd& tat);
// D = (tat + lambda prior) (aat + lambda I)^-1 with lambda = ridge * mean(diag(aat)).
Eigen::MatrixXd solve_decoder(const Eigen::MatrixXd& aat, const Eigen::MatrixXd& tat, const Eigen::MatrixXd& prior, double ridge);

// The physical decoder of a phase's joint coder: column j is D.col(atom_j) / s_j.
Eigen::MatrixXd physical_decoder(const MultiFocusDictionary& dict, int phase);

// Learns the four decoders for blind coding with `dict` under `eo` (its sparsity limit and error
// target), imaging `images` through `optics` with the camera's sensor. Kept in memory for the process
// and on disk in images.cache_dir (keyed like the learned atoms, plus everything above).
std::shared_ptr<const LearnedDecoder> learn_decoder(const MultiFocusDictionary& dict, const simulate::Optics& optics,
                                                    const ContextTraining& images, const EdofOptions& eo,
                                                    const DecoderTraining& t = {});

}  // namespace phasebench::sparse
