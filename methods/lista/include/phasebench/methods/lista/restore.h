#pragma once
// Extended depth of field by LISTA from one raw mosaic: every 8x8 raw patch at CFA phase 0 (even
// origins, stride 2 by default) goes through the network in batched GEMMs; the sharp patches are
// the decoder output plus the raw patch's per-colour DC, and overlaps are averaged (Sec. 4.5).
//
// The network knows CFA phase 0 only, so images whose patch grid would need an odd origin (odd
// width or height) or that are smaller than a patch are padded on the right and bottom with a
// CFA-preserving mirror (each added column or row copies the one two before it, same colour) and
// the result is cropped back.
#include <Eigen/Dense>
#include <functional>
#include <utility>
#include <vector>

#include "phasebench/core/image.h"
#include "phasebench/methods/lista/network.h"
#include "phasebench/simulate/camera.h"

namespace phasebench::lista {

struct RestoreOptions {
  int stride = 2;  // even: patch origins stay on CFA phase 0
  int chunk = 4096;  // patches per work item of a thread (bounds memory)
  double window_sigma_px = 0;  // overlap averaging: 0 uniform, > 0 a Gaussian window on each patch (sparse::patch_window)
};

struct RestoreStats {
  std::size_t patches = 0;
  double seconds = 0;
};

// A forward pass: raw patches (p^2 x N) -> decoder outputs (R x N).
using Forward = std::function<Eigen::MatrixXf(const Eigen::MatrixXf&)>;

// `raw`: one channel, the mosaic in linear units, the network's CFA from (0, 0) (checked against the
// provenance when it names one). Returns linear RGB of raw's size, clamped to [0, 1]. `forward`
// replaces the float pass (the fixed-point emulation uses it).
Image restore_lista(const Image& raw, const Network& net, simulate::Cfa cfa, const RestoreOptions& opt,
                    RestoreStats* stats = nullptr, const Forward& forward = {});

// Raw patches (p^2 x N, per-colour DC removed) of a mosaic at the given origins, and their DC (3 x N).
struct RawPatches {
  Eigen::MatrixXf y;
  Eigen::MatrixXf dc;
};
RawPatches raw_patches(const Image& raw, simulate::Cfa cfa, const std::vector<std::pair<int, int>>& origins, int patch);

// Pads a mosaic to even sides of at least `min_side` with the CFA-preserving mirror (see above).
Image pad_mosaic(const Image& raw, int min_side);

// Calibration patches for the fixed-point scales: the image's own raw patches on an 8-px grid (what
// a camera would calibrate on), per-colour DC removed.
Eigen::MatrixXf calibration_patches(const Image& raw, int patch, simulate::Cfa cfa);

}  // namespace phasebench::lista
