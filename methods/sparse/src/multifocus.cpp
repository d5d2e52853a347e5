#include "phasebench/methods/sparse/multifocus.h"

#include "matrix_cache.h"

#include <cmath>
#include <map>
#include <mutex>
#include <sstream>
#include <string>

#include <spdlog/spdlog.h>

#include <optional>

#include "phasebench/core/error.h"
#include "phasebench/core/npy.h"
#include "phasebench/core/parallel.h"
#include "phasebench/core/sha256.h"
#include "phasebench/core/rng.h"
#include "phasebench/methods/sparse/patches.h"
#include "phasebench/simulate/imaging.h"
#include "phasebench/simulate/psi_map.h"
#include "phasebench/simulate/sensor.h"

namespace phasebench::sparse {
namespace fs = std::filesystem;
using simulate::Cfa;
using simulate::Kernel;

Eigen::MatrixXd blur_atoms(const Eigen::MatrixXd& atoms, const std::vector<Kernel>& psf, int p) {
  const int channels = static_cast<int>(psf.size());
  if (atoms.rows() != channels * p * p) throw Error("blur_atoms: atom size does not match channels x patch^2");
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(atoms.rows(), atoms.cols());
  for (int c = 0; c < channels; ++c) {
    const Kernel& k = psf[c];
    const int r = k.size / 2;
    // Only kernel taps within +-(p-1) of the centre connect two pixels of the patch.
    const int reach = std::min(r, p - 1);
#pragma omp parallel for schedule(static)
    for (Eigen::Index a = 0; a < atoms.cols(); ++a)
      for (int y = 0; y < p; ++y)
        for (int x = 0; x < p; ++x) {
          double s = 0;
          for (int dy = -reach; dy <= reach; ++dy) {
            const int sy = y - dy;
            if (sy < 0 || sy >= p) continue;
            for (int dx = -reach; dx <= reach; ++dx) {
              const int sx = x - dx;
              if (sx < 0 || sx >= p) continue;
              s += atoms((c * p + sy) * p + sx, a) * k.at(r + dx, r + dy);
            }
          }
          out((c * p + y) * p + x, a) = s;
        }
  }
  return out;
}

std::vector<int> patch_cfa_colours(Cfa cfa, int px, int py, int p) {
  std::vector<int> col(std::size_t(p) * p);
  for (int y = 0; y < p; ++y)
    for (int x = 0; x < p; ++x) col[std::size_t(y) * p + x] = simulate::cfa_colour(cfa, x + px, y + py);
  return col;
}

Eigen::MatrixXd bayer_operator(Cfa cfa, int px, int py, int p) {
  const auto col = patch_cfa_colours(cfa, px, py, p);
  Eigen::MatrixXd b = Eigen::MatrixXd::Zero(p * p, 3 * p * p);
  for (int i = 0; i < p * p; ++i) b(i, col[i] * p * p + i) = 1.0;
  return b;
}

Eigen::MatrixXd remove_mosaic_dc(Eigen::MatrixXd& m, const std::vector<int>& colours) {
  Eigen::MatrixXd dc = Eigen::MatrixXd::Zero(3, m.cols());
  int n[3] = {0, 0, 0};
  for (int c : colours) ++n[c];
  for (Eigen::Index j = 0; j < m.cols(); ++j) {
    for (std::size_t i = 0; i < colours.size(); ++i) dc(colours[i], j) += m(Eigen::Index(i), j);
    for (int c = 0; c < 3; ++c)
      if (n[c]) dc(c, j) /= n[c];
    for (std::size_t i = 0; i < colours.size(); ++i) m(Eigen::Index(i), j) -= dc(colours[i], j);
  }
  return dc;
}

ContextTraining context_from_dictionary(const Dictionary& sharp) {
  ContextTraining t;
  t.files = dictionary_training_files(sharp);
  t.photo_values = trained_on_values(sharp);
  if (!sharp.dir.empty()) t.cache_dir = sharp.dir / "context-blur";
  return t;
}

namespace detail {
std::string cache_key(const Dictionary& d, const simulate::Optics& o, const ContextTraining& t) {
  nlohmann::json cam = o.config().to_json();
  if (cam.contains("sensor")) cam["sensor"].erase("noise");  // imaging without noise: the noise is not an input
  cam.erase("name");
  Sha256 h;
  // Bump the version when the imaging or PSF code changes its numbers: cached atoms would be stale.
  const std::string c = std::string(kContextBlurCacheVersion) + cam.dump();
  h.update(c.data(), c.size());
  h.update(d.atoms.data(), std::size_t(d.atoms.size()) * sizeof(double));
  std::ostringstream k;
  k.precision(17);
  k << "|" << d.atoms.rows() << "x" << d.atoms.cols() << "|" << t.samples << "|" << t.sparsity << "|" << t.ridge << "|" << t.seed << "|";
  for (const auto& f : t.files) k << sha256_file(f) << ",";
  if (t.photo_values && !t.files.empty()) k << "values|";  // the same files read another way (absent: older keys unchanged)
  for (const auto& im : t.images) {
    Sha256 hi;
    hi.update(im.data.data(), im.data.size() * sizeof(float));
    k << im.width << "x" << im.height << ":" << hi.hex_digest() << ",";
  }
  const std::string rest = k.str();
  h.update(rest.data(), rest.size());
  return h.hex_digest();
}

std::optional<Eigen::MatrixXd> read_cached(const ContextTraining& t, const std::string& key, Eigen::Index rows, Eigen::Index cols) {
  if (t.cache_dir.empty()) return std::nullopt;
  const fs::path f = t.cache_dir / (key + ".npy");
  if (!fs::exists(f)) return std::nullopt;
  try {
    const NpyArray a = read_npy(f);
    if (a.type != NpyType::F64 || a.shape.size() != 2 || a.shape[0] != cols || a.shape[1] != rows) return std::nullopt;
    Eigen::MatrixXd m(rows, cols);
    for (Eigen::Index j = 0; j < cols; ++j)
      for (Eigen::Index i = 0; i < rows; ++i) m(i, j) = a.as<double>()[j * rows + i];
    return m;
  } catch (const std::exception& e) {
    spdlog::debug("context-blur cache {}: unreadable ({}), learning again", f.string(), e.what());
    return std::nullopt;
  }
}

void write_cached(const ContextTraining& t, const std::string& key, const Eigen::MatrixXd& m) {
  if (t.cache_dir.empty()) return;
  try {
    fs::create_directories(t.cache_dir);
    std::vector<double> v(std::size_t(m.size()));
    for (Eigen::Index j = 0; j < m.cols(); ++j)  // row-major [atoms, dim], as dictionary.npy
      for (Eigen::Index i = 0; i < m.rows(); ++i) v[std::size_t(j * m.rows() + i)] = m(i, j);
    write_npy(t.cache_dir / (key + ".npy"), make_npy(NpyType::F64, {m.cols(), m.rows()}, v));
  } catch (const std::exception& e) {
    spdlog::debug("context-blur cache {}: not written ({})", t.cache_dir.string(), e.what());
  }
}
}  // namespace detail

namespace {
// Learned atoms are a pure function of (dictionary, camera optics, Psi, training set): kept in
// memory for the process (the harness builds blind, told and depth dictionaries from the same
// atoms) and on disk beside the dictionary for the next process.
std::mutex cache_mu;
std::map<std::string, Eigen::MatrixXd> cache;

std::string psi_key(const std::string& base, double psi) {
  std::ostringstream k;
  k.precision(17);
  k << base << "|" << psi;
  return sha256_hex(k.str());
}
}  // namespace

using detail::cache_key;
using detail::read_cached;
using detail::write_cached;

void clear_learned_atoms_memory_cache() {
  std::lock_guard<std::mutex> lock(cache_mu);
  cache.clear();
}

std::vector<Eigen::MatrixXd> learn_blurred_atoms(const Dictionary& sharp, const simulate::Optics& optics,
                                                 const std::vector<double>& psis, const ContextTraining& given,
                                                 std::vector<Eigen::MatrixXd>* dc_shift) {
  const std::string base = cache_key(sharp, optics, given);
  std::vector<std::string> keys;
  for (double psi : psis) keys.push_back(psi_key(base, psi));
  {
    std::lock_guard<std::mutex> lock(cache_mu);
    // A cached matrix from memory or disk (the DC shifts under "dc-" + the atoms' key).
    auto lookup = [&](const std::string& k, Eigen::Index rows) -> const Eigen::MatrixXd* {
      auto it = cache.find(k);
      if (it == cache.end()) {
        auto disk = read_cached(given, k, rows, sharp.atoms.cols());
        if (!disk) return nullptr;
        it = cache.emplace(k, *disk).first;
      }
      return &it->second;
    };
    std::vector<Eigen::MatrixXd> hit, hit_dc;
    for (const auto& k : keys) {
      const Eigen::MatrixXd* a = lookup(k, sharp.atoms.rows());
      const Eigen::MatrixXd* s = dc_shift ? lookup("dc-" + k, 3) : nullptr;
      if (!a || (dc_shift && !s)) break;
      hit.push_back(*a);
      if (s) hit_dc.push_back(*s);
    }
    if (hit.size() == psis.size()) {
      if (dc_shift) *dc_shift = std::move(hit_dc);
      return hit;
    }
  }
  // One BLAS thread: the products' last bits would otherwise depend on the thread count (and on
  // whatever else in the process set it), and the greedy coding below amplifies them (omp.cpp).
  const BlasSingleThread one_blas_thread;
  ContextTraining t = given;
  if (t.images.empty() && !t.files.empty()) t.images = read_training_images(t.files, t.photo_values);
  const int p = sharp.patch;
  if (t.images.empty()) throw UsageError("learned blur: no training images");
  // Sample patch origins over the images (seeded), the same for every Psi.
  Rng rng(t.seed);
  std::vector<Origins> origins(t.images.size());
  for (int s = 0; s < t.samples; ++s) {
    const std::size_t i = rng.below(t.images.size());
    const Image& im = t.images[i];
    origins[i].push_back({int(rng.below(im.width - p + 1)), int(rng.below(im.height - p + 1))});
  }
  Eigen::MatrixXd x(sharp.atoms.rows(), t.samples);
  Eigen::Index o = 0;
  for (std::size_t i = 0; i < t.images.size(); ++i) {
    if (origins[i].empty()) continue;
    const Eigen::MatrixXd xi = extract_patches(t.images[i], origins[i], p);
    x.middleCols(o, xi.cols()) = xi;
    o += xi.cols();
  }
  const Eigen::MatrixXd sharp_dc = remove_channel_dc(x, 3);  // 3 x N
  OmpOptions omp;
  omp.max_atoms = t.sparsity;
  const Eigen::MatrixXd z = BatchOmp(sharp.atoms).encode(x, omp).dense(sharp.size());  // K x N
  Eigen::MatrixXd zzt = z * z.transpose();
  const double lambda = t.ridge * std::max(1e-30, zzt.diagonal().mean());
  zzt.diagonal().array() += lambda;
  const Eigen::LDLT<Eigen::MatrixXd> solver(zzt);
  simulate::PsfCache psfs(optics);
  simulate::ImagingOptions io;
  io.model = simulate::BlurModel::Linear;  // one depth per image: both models coincide
  std::vector<Eigen::MatrixXd> out, shifts;
  for (double psi : psis) {
    Eigen::MatrixXd y(x.rows(), t.samples);
    o = 0;
    for (std::size_t i = 0; i < t.images.size(); ++i) {
      if (origins[i].empty()) continue;
      const Image& im = t.images[i];
      const auto map = simulate::constant_psi_map(optics.config(), im.width, im.height, psi);
      const Image blurred = simulate::form_coded_image(im, map, psfs, io);
      const Eigen::MatrixXd yi = extract_patches(blurred, origins[i], p);
      y.middleCols(o, yi.cols()) = yi;
      o += yi.cols();
    }
    const Eigen::MatrixXd blurred_dc = remove_channel_dc(y, 3);
    // A = Y Z^T (Z Z^T + lambda I)^-1, i.e. A^T = solve(ZZ^T + lambda, Z Y^T)
    out.push_back(solver.solve(z * y.transpose()).transpose());
    // The same regression for the light the blur moves across each patch's border.
    shifts.push_back(solver.solve(z * (blurred_dc - sharp_dc).transpose()).transpose());  // 3 x K
  }
  std::lock_guard<std::mutex> lock(cache_mu);
  for (std::size_t j = 0; j < psis.size(); ++j) {
    cache[keys[j]] = out[j];
    write_cached(given, keys[j], out[j]);
    cache["dc-" + keys[j]] = shifts[j];
    write_cached(given, "dc-" + keys[j], shifts[j]);
  }
  if (dc_shift) *dc_shift = std::move(shifts);
  return out;
}

MultiFocusDictionary::MultiFocusDictionary(const Dictionary& sharp, const simulate::Optics& optics,
                                           const MultiFocusOptions& opt)
    : sharp_(sharp), opt_(opt), cfa_(optics.config().sensor.cfa) {
  if (opt_.psis.empty()) throw UsageError("multi-focus dictionary: no Psi values");
  if (sharp.channels != 3 || optics.config().channels.size() != 3)
    throw UsageError("multi-focus dictionary: needs an RGB dictionary and a three-channel camera");
  const int p = sharp.patch;
  std::vector<Eigen::MatrixXd> blurred, shifts;  // shifts: learned DC shift per Psi (3 x K), context blur only
  if (!opt_.context.images.empty() || !opt_.context.files.empty()) {
    blurred = learn_blurred_atoms(sharp, optics, opt_.psis, opt_.context, opt_.predict_dc ? &shifts : nullptr);
  } else {
    for (double psi : opt_.psis) {
      std::vector<Kernel> k;
      for (int c = 0; c < 3; ++c) k.push_back(optics.channel_psf(c, psi));
      blurred.push_back(blur_atoms(sharp.atoms, k, p));  // H_Psi D
    }
  }
  for (int phase = 0; phase < 4; ++phase) {
    const int px = phase % 2, py = phase / 2;
    const Eigen::MatrixXd b = bayer_operator(cfa_, px, py, p);
    const auto colours = patch_cfa_colours(cfa_, px, py, p);
    std::vector<Eigen::MatrixXd> cols;
    std::vector<std::vector<Column>> meta;
    for (std::size_t j = 0; j < opt_.psis.size(); ++j) {
      Eigen::MatrixXd m = b * blurred[j];  // B H_Psi D (Eq. 61)
      const Eigen::MatrixXd mosaic_dc = remove_mosaic_dc(m, colours);  // 3 x K
      std::vector<Column> cm;
      Eigen::MatrixXd kept(m.rows(), m.cols());
      int n = 0;
      for (Eigen::Index a = 0; a < m.cols(); ++a) {
        const double s = m.col(a).norm();
        if (s < opt_.min_norm) {
          if (phase == 0) ++dropped_;
          continue;
        }
        kept.col(n++) = m.col(a) / s;
        cm.push_back({static_cast<int>(j), static_cast<int>(a), s});
        if (opt_.predict_dc)  // the colour sites' mean of B H D, plus (learned) the shift of the channel's mean
          for (int c = 0; c < 3; ++c) cm.back().dc_shift[std::size_t(c)] = mosaic_dc(c, a) + (shifts.empty() ? 0.0 : shifts[j](c, a));
      }
      if (n == 0)
        throw UsageError("multi-focus dictionary: every atom vanishes at Psi " + std::to_string(opt_.psis[j]) +
                         " (min_norm " + std::to_string(opt_.min_norm) + ")");
      kept.conservativeResize(Eigen::NoChange, n);
      cols.push_back(kept);
      meta.push_back(cm);
    }
    // Sub-dictionaries alone and side by side.
    for (std::size_t j = 0; j < cols.size(); ++j) subs_.push_back({std::make_unique<BatchOmp>(cols[j]), meta[j]});
    Eigen::Index total = 0;
    for (auto& c : cols) total += c.cols();
    Eigen::MatrixXd all(cols[0].rows(), total);
    Coder joint;
    Eigen::Index o = 0;
    for (std::size_t j = 0; j < cols.size(); ++j) {
      all.middleCols(o, cols[j].cols()) = cols[j];
      o += cols[j].cols();
      joint.columns.insert(joint.columns.end(), meta[j].begin(), meta[j].end());
    }
    joint.omp = std::make_unique<BatchOmp>(all);
    joint_.push_back(std::move(joint));
  }
  // subs_ was filled phase-major: reorder to [sub * 4 + phase].
  std::vector<Coder> by_sub(subs_.size());
  const std::size_t k = opt_.psis.size();
  for (std::size_t phase = 0; phase < 4; ++phase)
    for (std::size_t j = 0; j < k; ++j) by_sub[j * 4 + phase] = std::move(subs_[phase * k + j]);
  subs_ = std::move(by_sub);
}

}  // namespace phasebench::sparse
