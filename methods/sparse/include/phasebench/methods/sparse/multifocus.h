#pragma once
// The multi-focus dictionary of Eq. 58, D_Psi = [H_Psi1 D, ..., H_Psik D], seen through the Bayer
// operator B of Eq. 60-61 so that one pursuit on raw mosaic patches demosaics and deblurs.
//
// Blurring an 8x8 atom: the atom has no context outside the patch. We take the context to be the
// patch's own DC (the atoms are DC-free per channel, so the surround is zero), convolve the atom with
// the channel's full PSF and keep the central 8x8 ("zero-context blur"). The light the true
// neighbourhood would blur into the patch is not modelled by any atom; it is mostly low-frequency and
// is absorbed by the per-channel DC of the observed patch and the error target. Tests check the
// blur against a direct 2-D convolution of the zero-padded atom.
//
// Per sub-dictionary and CFA phase: blurred atoms -> B (keep each pixel's CFA colour) -> per-colour
// DC removal over that colour's sites -> unit norm, remembering the norm s so that a coefficient a
// of the normalised atom means a / s of the sharp atom. Atoms whose norm falls below `min_norm`
// (detail the blur erased) are dropped: their coefficients would only amplify noise.
#include <Eigen/Dense>
#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <vector>

#include "phasebench/methods/sparse/dictionary.h"
#include "phasebench/methods/sparse/omp.h"
#include "phasebench/simulate/camera.h"
#include "phasebench/simulate/optics.h"

namespace phasebench::sparse {

// Zero-context blur of every atom (columns, layout of patches.h) with one kernel per channel.
Eigen::MatrixXd blur_atoms(const Eigen::MatrixXd& atoms, const std::vector<simulate::Kernel>& psf, int patch);
// The Bayer sampling operator of a patch whose top-left pixel has CFA phase (px, py): a
// (patch^2) x (3 patch^2) 0/1 matrix keeping, for each pixel, its CFA colour.
Eigen::MatrixXd bayer_operator(simulate::Cfa cfa, int phase_x, int phase_y, int patch);
// CFA colour (0 R, 1 G, 2 B) of each pixel of a patch with that phase.
std::vector<int> patch_cfa_colours(simulate::Cfa cfa, int phase_x, int phase_y, int patch);
// Removes, per colour, the mean over that colour's sites from each column; returns the means (3 x N).
Eigen::MatrixXd remove_mosaic_dc(Eigen::MatrixXd& mosaic_patches, const std::vector<int>& colours);

// Learned ("context") blurred atoms: the sharp training patches X ~ D Z are imaged through the camera
// at each Psi over their whole images, so every observed patch Y carries the light its real
// neighbourhood blurs into it; the blurred atoms are the least-squares map from sharp codes to
// observed patches, H_Psi D := Y Z^T (Z Z^T + lambda I)^-1 (per-channel DC removed from Y).
//
// Learning them images every training image at every Psi (seconds per command), so the result is
// also kept on disk, beside the dictionary: `cache_dir`/<key>.npy (float64, exact), the key a SHA-256
// of everything the atoms depend on (camera optics without its noise, the dictionary's atoms, these
// options, the training files' SHA-256 and the Psi). A cache that cannot be written is skipped.
constexpr const char* kContextBlurCacheVersion = "phasebench.context-blur/2";
struct ContextTraining {
  std::vector<Image> images;  // linear RGB, e.g. the dictionary's own training images ...
  std::vector<std::filesystem::path> files;  // ... or their files, read only when the cache misses
  std::filesystem::path cache_dir;           // empty: no disk cache
  int samples = 30000;        // patches drawn from them
  int sparsity = 8;           // atoms per sharp code
  double ridge = 1e-4;        // lambda relative to the mean diagonal of Z Z^T
  std::uint64_t seed = 1;
  bool photo_values = false;  // files read as their stored values (the dictionary's photo_encoding)
};

struct MultiFocusOptions {
  std::vector<double> psis{0, 4, 8};
  double min_norm = 0.02;
  // Predicted patch DC: restore_edof takes a patch's sharp per-colour DC as the raw's less the DC its
  // blurred atoms bring (Column::dc_shift) instead of the raw's alone. The raw patch's DC is the sharp
  // patch's plus the light the blur moves across the patch's border; with learned context blur that
  // shift is learned with the atoms, the regression of (blurred mean - sharp mean) per channel on the
  // sharp codes, so the coding atoms (DC removed) are the same either way; with zero-context blur it is
  // the mean of the zero-surround blurred atom.
  bool predict_dc = false;
  // With images or files: learned context blur (above); without: zero-context blur of each atom.
  ContextTraining context;
};

// The context training set of a dictionary: its own training images (their files, checked against
// the SHA-256 recorded with the dictionary), cached in the dictionary's folder (context-blur/).
ContextTraining context_from_dictionary(const Dictionary& sharp);

// H_Psi D for every Psi, learned from the context training set (columns as in the dictionary).
// Results are kept in memory for the process and on disk in t.cache_dir.
// `dc_shift` (optional): per Psi, 3 x K, the regression of each blurred patch's per-channel mean less its
// sharp patch's on the same codes (same ridge), cached beside the atoms.
std::vector<Eigen::MatrixXd> learn_blurred_atoms(const Dictionary& sharp, const simulate::Optics& optics,
                                                 const std::vector<double>& psis, const ContextTraining& t,
                                                 std::vector<Eigen::MatrixXd>* dc_shift = nullptr);
void clear_learned_atoms_memory_cache();  // tests: the next call reads the disk cache or learns

class MultiFocusDictionary {
 public:
  // PSFs from the optics at each Psi (on or off the camera's grid), the CFA from its sensor.
  MultiFocusDictionary(const Dictionary& sharp, const simulate::Optics& optics, const MultiFocusOptions& opt);

  struct Column {  // what column i of a coding dictionary stands for
    int sub;       // index into psis()
    int atom;      // sharp atom
    double norm;   // s: the sharp coefficient is a / s
    // With predict_dc: per colour, the DC that one unit of the sharp atom adds to the raw patch's
    // colour sites (so the sharp DC is the raw's less the sum of (a / s) dc_shift); else zero.
    std::array<double, 3> dc_shift{0, 0, 0};
  };
  struct Coder {
    std::unique_ptr<BatchOmp> omp;
    std::vector<Column> columns;
  };

  const Dictionary& sharp() const { return sharp_; }
  const std::vector<double>& psis() const { return opt_.psis; }
  simulate::Cfa cfa() const { return cfa_; }
  int patch() const { return sharp_.patch; }
  // All sub-dictionaries side by side (blind coding), for a CFA phase (px + 2 py).
  const Coder& joint(int phase) const { return joint_[phase]; }
  // One sub-dictionary alone (depth scoring, non-blind coding).
  const Coder& sub(int index, int phase) const { return subs_[std::size_t(index) * 4 + phase]; }
  int dropped_atoms() const { return dropped_; }
  bool predicts_dc() const { return opt_.predict_dc; }

 private:
  Dictionary sharp_;
  MultiFocusOptions opt_;
  simulate::Cfa cfa_;
  std::vector<Coder> joint_, subs_;
  int dropped_ = 0;
};

}  // namespace phasebench::sparse
