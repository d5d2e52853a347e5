#include "phasebench/methods/sparse/edof.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <string>

#include "phasebench/core/error.h"
#include "phasebench/methods/sparse/decoder.h"
#include "phasebench/methods/sparse/patches.h"

namespace phasebench::sparse {

Image restore_edof(const Image& raw, const MultiFocusDictionary& dict, const EdofOptions& opt, EdofStats* stats,
                   const LearnedDecoder* decoder, const EdofOracle* oracle) {
  const auto t0 = std::chrono::steady_clock::now();
  if (raw.channels != 1) throw UsageError("restore: the raw image must have one channel (a Bayer mosaic)");
  if (opt.stride < 1) throw UsageError("restore: stride must be >= 1");
  if (opt.sub >= static_cast<int>(dict.psis().size())) throw UsageError("restore: sub-dictionary index out of range");
  if (decoder && opt.sub >= 0) throw UsageError("restore: a learned decoder is for blind coding (all sub-dictionaries)");
  for (float v : raw.data)
    if (!std::isfinite(v)) throw UsageError("restore: the raw image contains NaN or inf");
  const bool oracle_dc = oracle && oracle->dc, oracle_codes = oracle && oracle->codes;
  const bool predict_dc = dict.predicts_dc() && !oracle_dc && !decoder;
  if (oracle_dc || oracle_codes) {
    if (!oracle->truth || oracle->truth->channels != 3 || oracle->truth->width != raw.width || oracle->truth->height != raw.height)
      throw Error("restore: the EDOF oracle needs the RGB truth of the raw's size");
    if (decoder) throw UsageError("restore: the EDOF oracle decodes with the sharp atoms, not a learned decoder");
  }
  const int p = dict.patch();
  const Origins all = patch_grid(raw.width, raw.height, p, opt.stride);
  const double sigma = opt.noise_sigma_dn / 255.0;
  OmpOptions omp;
  omp.max_atoms = opt.max_atoms;
  omp.target_error_sq = opt.error_gain * (p * p - 3) * sigma * sigma;
  Image sum(raw.width, raw.height, 3), weight(raw.width, raw.height, 1);
  const std::vector<float> window = patch_window(p, opt.window_sigma_px);
  const Eigen::MatrixXd& d = dict.sharp().atoms;
  EdofStats st;
  st.sub_usage.assign(dict.psis().size(), 0.0);
  double atoms_used = 0;
  // The oracle's codes: OMP on the true patch (DC-free per channel) over the unit-norm sharp atoms.
  std::unique_ptr<BatchOmp> sharp_coder;
  OmpOptions sharp_omp;
  sharp_omp.max_atoms = opt.max_atoms;
  if (oracle_codes) sharp_coder = std::make_unique<BatchOmp>(d);
  for (int phase = 0; phase < 4; ++phase) {
    const Origins o = origins_of_phase(all, phase);
    if (o.empty()) continue;
    const auto& coder = opt.sub < 0 ? dict.joint(phase) : dict.sub(opt.sub, phase);
    Eigen::MatrixXd y = extract_patches(raw, o, p);
    Eigen::MatrixXd dc = remove_mosaic_dc(y, patch_cfa_colours(dict.cfa(), phase % 2, phase / 2, p));
    SparseCodes z;
    if (oracle_dc || oracle_codes) {
      Eigen::MatrixXd t = extract_patches(*oracle->truth, o, p);
      const Eigen::MatrixXd true_dc = remove_channel_dc(t, 3);
      if (oracle_dc) dc = true_dc;
      if (oracle_codes) z = sharp_coder->encode(t, sharp_omp);
    }
    if (!oracle_codes) z = coder.omp->encode(y, omp);
    // Sharp patches: per-colour DC + D (a / s) (Eq. 58: the same sharp atoms behind every sub-dictionary),
    // or per-colour DC + D_dec a with a learned decoder.
    const Eigen::MatrixXd* dec = decoder ? &decoder->atoms[std::size_t(phase)] : nullptr;
    if (dec && dec->cols() != Eigen::Index(coder.columns.size())) throw Error("restore: the decoder belongs to another dictionary");
    Eigen::MatrixXd x(d.rows(), Eigen::Index(o.size()));
    const int pp = p * p;
#pragma omp parallel for schedule(static)
    for (int i = 0; i < z.signals; ++i) {
      auto col = x.col(i);
      for (int c = 0; c < 3; ++c) col.segment(c * pp, pp).setConstant(dc(c, i));
      for (int j = 0; j < z.count[i]; ++j) {
        const std::size_t k = std::size_t(i) * z.stride + j;
        if (dec) {
          col.noalias() += z.coef[k] * dec->col(z.atom[k]);
          continue;
        }
        if (oracle_codes) {  // a code over D itself
          col.noalias() += z.coef[k] * d.col(z.atom[k]);
          continue;
        }
        const auto& m = coder.columns[z.atom[k]];
        col.noalias() += (z.coef[k] / m.norm) * d.col(m.atom);
        if (predict_dc)  // the DC this atom's blur brought into the raw patch is not the sharp patch's
          for (int c = 0; c < 3; ++c) col.segment(c * pp, pp).array() -= (z.coef[k] / m.norm) * m.dc_shift[std::size_t(c)];
      }
    }
    for (int i = 0; i < z.signals; ++i) {
      atoms_used += z.count[i];
      if (oracle_codes) continue;  // codes over D: no sub-dictionary
      for (int j = 0; j < z.count[i]; ++j) {
        const std::size_t k = std::size_t(i) * z.stride + j;
        st.sub_usage[coder.columns[z.atom[k]].sub] += z.coef[k] * z.coef[k];
      }
    }
    accumulate_patches(sum, weight, x, o, p, window);
    st.patches += o.size();
  }
  Image out = average_patches(sum, weight);
  for (float& v : out.data) v = std::clamp(v, 0.0f, 1.0f);  // the sensor's range
  double tot = 0;
  for (double u : st.sub_usage) tot += u;
  if (tot > 0)
    for (double& u : st.sub_usage) u /= tot;
  st.mean_atoms = st.patches ? atoms_used / double(st.patches) : 0;
  st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (stats) *stats = st;
  return out;
}

}  // namespace phasebench::sparse
