#pragma once
// Extended depth of field from one raw mosaic (Sec. 4.3-4.4): every 8x8 raw patch is coded over the
// multi-focus Bayer dictionary (blind across its Psi values, Eq. 58-61), the sharp RGB patch is the
// sharp dictionary times the recovered coefficients plus the patch's per-colour DC, and
// overlapping patches are averaged.
#include "phasebench/core/image.h"
#include "phasebench/methods/sparse/multifocus.h"
#include "phasebench/simulate/imaging.h"

namespace phasebench::sparse {

struct EdofOptions {
  int stride = 2;                // 1: full overlap (all four CFA phases); 2: one phase (Sec. 4.4.1)
  int max_atoms = 8;             // sparsity limit per patch
  double noise_sigma_dn = 3;     // AWGN of the raw in 8-bit DN: sets the error target
  double error_gain = 1.15;      // target ||r||^2 = gain * (sites - 3) * sigma^2
  int sub = -1;                  // -1: blind over all sub-dictionaries; k: only sub-dictionary k (told Psi)
  double window_sigma_px = 0;    // overlap averaging: 0 uniform, > 0 a Gaussian window on each patch (patch_window)
  // DC back-projection (our addition): after the pursuit, this many times re-image the estimate through
  // each patch's Psi (the sub-dictionary holding most of its code's energy; told: the told one),
  // mosaic it, and add to every patch, per colour, the mean over its sites of raw - re-imaged, times
  // dc_step: a Landweber iteration on the patch DCs, which the pursuit's DC-free atoms cannot move.
  int dc_iterations = 0;
  double dc_step = 1.0;
  int dc_vote_px = 32;  // blind: a patch's Psi by the code energies of the patches within this box radius
};

struct EdofStats {
  std::size_t patches = 0;
  double mean_atoms = 0;
  double seconds = 0;
  std::vector<double> sub_usage;  // share of coefficients' energy per sub-dictionary (blind)
  std::vector<double> dc_psi_share;  // DC back-projection: share of patches re-imaged through each sub-dictionary's Psi
};

struct LearnedDecoder;  // decoder.h

// What limits the pursuit (an oracle, never a method: it reads the truth). Each patch's sharp estimate
// is DC + D (a / s); `dc` takes the DC from the true patch (its per-channel mean over the patch)
// instead of the raw's per-colour mean, `codes` takes a from OMP on the true patch less its DC over
// the sharp atoms D (the same sparsity limit, no error target) instead of from the raw over the
// multi-focus dictionary. Both: the dictionary's own representation of the truth.
struct EdofOracle {
  const Image* truth = nullptr;  // the all-in-focus truth, the raw's size and space
  bool dc = false;
  bool codes = false;
};

// `raw`: one channel, the mosaic in linear units [0, 1] with the dictionary's CFA starting at (0, 0).
// `decoder`: a learned decoder for blind coding with `dict` (decoder.h); null decodes with the sharp atoms.
// `oracle`: see EdofOracle (the harness's oracles only). `psfs`: the camera's PSFs, needed (and
// only read) when opt.dc_iterations > 0.
Image restore_edof(const Image& raw, const MultiFocusDictionary& dict, const EdofOptions& opt, EdofStats* stats = nullptr,
                   const LearnedDecoder* decoder = nullptr, const EdofOracle* oracle = nullptr,
                   simulate::PsfCache* psfs = nullptr);

}  // namespace phasebench::sparse
