#include "phasebench/methods/sparse/edof.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <memory>
#include <string>

#include "phasebench/core/error.h"
#include "phasebench/methods/sparse/decoder.h"
#include "phasebench/methods/sparse/patches.h"
#include "phasebench/simulate/psi_map.h"
#include "phasebench/simulate/sensor.h"

namespace phasebench::sparse {

Image restore_edof(const Image& raw, const MultiFocusDictionary& dict, const EdofOptions& opt, EdofStats* stats,
                   const LearnedDecoder* decoder, const EdofOracle* oracle, simulate::PsfCache* psfs) {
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
  if (opt.dc_iterations < 0) throw UsageError("restore: dc_iterations must be >= 0");
  if (opt.dc_iterations > 0 && !psfs) throw Error("restore: DC back-projection needs the camera's PSFs");
  const bool back_project = opt.dc_iterations > 0 && !oracle_dc;  // the truth's DC needs no correction
  const int p = dict.patch();
  const Origins all = patch_grid(raw.width, raw.height, p, opt.stride);
  // Per phase: the patches' origins and each patch's Psi (sub-dictionary index), for the back-projection.
  std::array<Origins, 4> phase_origins;
  std::array<std::vector<int>, 4> phase_sub;
  std::array<std::vector<double>, 4> phase_energy;  // per patch and sub-dictionary: its code's energy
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
  const int pp = p * p;
  const std::size_t ns = dict.psis().size();
  // Patches go through in chunks, in order (the same sums as all at once): the working matrices stay
  // a few MB and are reused, where one phase's 96k patches at once took ~150 MB of fresh pages a call.
  const std::size_t chunk = 4096;
  Eigen::MatrixXd raw_chunk, sharp_chunk, truth_chunk;  // reused from chunk to chunk
  for (int phase = 0; phase < 4; ++phase) {
    const Origins o = origins_of_phase(all, phase);
    if (o.empty()) continue;
    const auto& coder = opt.sub < 0 ? dict.joint(phase) : dict.sub(opt.sub, phase);
    const auto colours = patch_cfa_colours(dict.cfa(), phase % 2, phase / 2, p);
    // Sharp patches: per-colour DC + D (a / s) (Eq. 58: the same sharp atoms behind every sub-dictionary),
    // or per-colour DC + D_dec a with a learned decoder.
    const Eigen::MatrixXd* dec = decoder ? &decoder->atoms[std::size_t(phase)] : nullptr;
    if (dec && dec->cols() != Eigen::Index(coder.columns.size())) throw Error("restore: the decoder belongs to another dictionary");
    // For the back-projection only: each patch's origin, its code's energy per sub-dictionary and the
    // sub-dictionary holding most of it (told: the told one; -1 for an empty code).
    auto& subs = phase_sub[std::size_t(phase)];
    auto& pe = phase_energy[std::size_t(phase)];
    if (back_project) {
      phase_origins[std::size_t(phase)] = o;
      subs.assign(o.size(), opt.sub);
      pe.assign(o.size() * ns, 0.0);
    }
    for (std::size_t first = 0; first < o.size(); first += chunk) {
      const Origins oc(o.begin() + std::ptrdiff_t(first), o.begin() + std::ptrdiff_t(std::min(o.size(), first + chunk)));
      raw_chunk = extract_patches(raw, oc, p);
      Eigen::MatrixXd dc = remove_mosaic_dc(raw_chunk, colours);
      SparseCodes z;
      if (oracle_dc || oracle_codes) {
        truth_chunk = extract_patches(*oracle->truth, oc, p);
        const Eigen::MatrixXd true_dc = remove_channel_dc(truth_chunk, 3);
        if (oracle_dc) dc = true_dc;
        if (oracle_codes) z = sharp_coder->encode(truth_chunk, sharp_omp);
      }
      if (!oracle_codes) z = coder.omp->encode(raw_chunk, omp);
      sharp_chunk.resize(d.rows(), Eigen::Index(oc.size()));
#pragma omp parallel for schedule(static)
      for (int i = 0; i < z.signals; ++i) {
        auto col = sharp_chunk.col(i);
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
        const std::size_t n = first + std::size_t(i);  // the patch's index in its phase
        for (int j = 0; j < z.count[i]; ++j) {
          const std::size_t k = std::size_t(i) * z.stride + j;
          const int sub = coder.columns[z.atom[k]].sub;
          st.sub_usage[std::size_t(sub)] += z.coef[k] * z.coef[k];
          if (back_project) pe[n * ns + std::size_t(sub)] += z.coef[k] * z.coef[k];
        }
        if (back_project && opt.sub < 0 && z.count[i] > 0) {
          const auto e = pe.begin() + std::ptrdiff_t(n * ns);
          subs[n] = int(std::max_element(e, e + std::ptrdiff_t(ns)) - e);
        }
      }
      accumulate_patches(sum, weight, sharp_chunk, oc, p, window);
    }
    st.patches += o.size();
  }
  Image out = average_patches(sum, weight);
  if (back_project) {
    // Patches with an empty code (flat) take the image's most used Psi.
    const int fallback = opt.sub >= 0 ? opt.sub
                                      : int(std::max_element(st.sub_usage.begin(), st.sub_usage.end()) - st.sub_usage.begin());
    const simulate::CameraConfig& cam = psfs->optics().config();
    simulate::ImagingOptions io;
    io.model = simulate::BlurModel::Linear;  // one Psi per re-imaged frame
    // Blind: each patch's Psi by the code energy of every patch within dc_vote_px (a box), so that
    // one patch's stray choice of sub-dictionary does not re-image it through the wrong PSF.
    if (opt.sub < 0 && opt.dc_vote_px > 0) {
      const int W = raw.width, H = raw.height, R = opt.dc_vote_px;
      std::vector<double> integral(std::size_t(W + 1) * (H + 1) * ns, 0.0);  // summed-area table per sub
      auto I = [&](int x, int y, std::size_t j) -> double& { return integral[(std::size_t(y) * (W + 1) + x) * ns + j]; };
      for (int phase = 0; phase < 4; ++phase)
        for (std::size_t i = 0; i < phase_origins[std::size_t(phase)].size(); ++i) {
          const auto [ox, oy] = phase_origins[std::size_t(phase)][i];
          for (std::size_t j = 0; j < ns; ++j) I(ox + 1, oy + 1, j) += phase_energy[std::size_t(phase)][i * ns + j];
        }
      for (int y = 1; y <= H; ++y)
        for (int x = 1; x <= W; ++x)
          for (std::size_t j = 0; j < ns; ++j) I(x, y, j) += I(x - 1, y, j) + I(x, y - 1, j) - I(x - 1, y - 1, j);
      for (int phase = 0; phase < 4; ++phase)
        for (std::size_t i = 0; i < phase_origins[std::size_t(phase)].size(); ++i) {
          const auto [ox, oy] = phase_origins[std::size_t(phase)][i];
          const int x0 = std::max(0, ox - R), y0 = std::max(0, oy - R), x1 = std::min(W, ox + R + 1), y1 = std::min(H, oy + R + 1);
          double best = 0;
          for (std::size_t j = 0; j < ns; ++j) {
            const double v = I(x1, y1, j) - I(x0, y1, j) - I(x1, y0, j) + I(x0, y0, j);
            if (v > best) best = v, phase_sub[std::size_t(phase)][i] = int(j);
          }
        }
    }
    std::vector<char> used(dict.psis().size(), 0);
    st.dc_psi_share.assign(ns, 0.0);
    for (auto& subs : phase_sub)
      for (int& j : subs) {
        used[std::size_t(j = j < 0 ? fallback : j)] = 1;
        st.dc_psi_share[std::size_t(j)] += 1.0 / double(st.patches);
      }
    for (int it = 0; it < opt.dc_iterations; ++it) {
      std::vector<Image> residual(dict.psis().size());  // raw - mosaic(h_Psi * estimate), per used Psi
      for (std::size_t j = 0; j < used.size(); ++j) {
        if (!used[j]) continue;
        const Image again = simulate::mosaic(
            simulate::form_coded_image(out, simulate::constant_psi_map(cam, raw.width, raw.height, dict.psis()[j]), *psfs, io),
            dict.cfa());
        residual[j] = raw;
#pragma omp parallel for schedule(static)
        for (std::size_t q = 0; q < raw.data.size(); ++q) residual[j].data[q] -= again.data[q];
      }
      Image corr(raw.width, raw.height, 3);
      for (int phase = 0; phase < 4; ++phase) {
        const Origins& o = phase_origins[std::size_t(phase)];
        const auto colours = patch_cfa_colours(dict.cfa(), phase % 2, phase / 2, p);
        std::vector<std::array<double, 3>> mean(o.size());  // per patch and colour: dc_step x the residual's mean
#pragma omp parallel for schedule(static)
        for (std::size_t i = 0; i < o.size(); ++i) {
          const Image& r = residual[std::size_t(phase_sub[std::size_t(phase)][i])];
          double m[3] = {0, 0, 0};
          int n[3] = {0, 0, 0};
          for (int y = 0; y < p; ++y)
            for (int x = 0; x < p; ++x) {
              const int c = colours[std::size_t(y * p + x)];
              m[c] += r.at(o[i].first + x, o[i].second + y, 0);
              ++n[c];
            }
          for (int c = 0; c < 3; ++c) mean[i][std::size_t(c)] = n[c] ? opt.dc_step * m[c] / n[c] : 0.0;
        }
        // Added in the patches' order within bands of rows, as accumulate_patches adds: the same bytes.
        for_patch_rows_in_bands(raw.height, o, p, [&](std::size_t i, int y) {
          const auto [ox, oy] = o[i];
          for (int x = 0; x < p; ++x) {
            const float w = window.empty() ? 1.0f : window[std::size_t(y * p + x)];
            for (int c = 0; c < 3; ++c) corr.at(ox + x, oy + y, c) += float(w * mean[i][std::size_t(c)]);
          }
        });
      }
#pragma omp parallel for schedule(static)
      for (int y = 0; y < raw.height; ++y)
        for (int x = 0; x < raw.width; ++x) {
          const float w = weight.at(x, y, 0);
          if (w > 0)
            for (int c = 0; c < 3; ++c) out.at(x, y, c) += corr.at(x, y, c) / w;
        }
    }
  }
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
