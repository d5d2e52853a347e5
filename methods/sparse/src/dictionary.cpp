#include "phasebench/methods/sparse/dictionary.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdlib>
#include <numeric>
#include <optional>

#include "phasebench/core/atomic_file.h"
#include "phasebench/core/error.h"
#include "phasebench/core/json_fields.h"
#include "phasebench/core/image_io.h"
#include "phasebench/core/npy.h"
#include "phasebench/core/paths.h"
#include "phasebench/core/rng.h"
#include "phasebench/core/sha256.h"
#include "phasebench/methods/sparse/omp.h"
#include "phasebench/methods/sparse/patches.h"
#include "phasebench/simulate/dataset.h"

namespace phasebench::sparse {
namespace fs = std::filesystem;

std::vector<Image> read_training_images(const std::vector<fs::path>& files, bool photo_values) {
  std::vector<Image> rgb;
  for (const auto& f : files) {
    Image im = photo_values ? read_rgb_values(f) : read_linear_rgb(f);  // grey is replicated to RGB, alpha dropped
    rgb.push_back(std::move(im));
  }
  return rgb;
}

bool trained_on_values(const Dictionary& d) { return d.provenance.value("photo_encoding", std::string("srgb")) == "values"; }

std::vector<fs::path> dictionary_training_files(const Dictionary& d) {
  if (!d.provenance.contains("image_sources") || !d.provenance.contains("sources"))
    throw UsageError("dictionary: its provenance does not name its training images (retrain with `phasebench sparse train`)");
  std::vector<fs::path> all;
  for (const auto& s : d.provenance["image_sources"]) {
    const std::string src = s.get<std::string>();
    const fs::path p = simulate::resolve_source(src);
    for (const auto& f : simulate::list_images(p)) all.push_back(f);
  }
  // Each record is matched to a file of the same name and content, each file used once: by name
  // alone would not do, every render of a set is called rgb.exr. Images added to a source since
  // are ignored (the recorded set is the training set).
  std::vector<std::string> digest(all.size());
  for (std::size_t k = 0; k < all.size(); ++k) digest[k] = sha256_file(all[k]);
  std::vector<bool> used(all.size(), false);
  std::vector<fs::path> out;
  for (const auto& rec : d.provenance["sources"]) {
    const std::string name = rec.at("file").get<std::string>(), sha = rec.at("sha256").get<std::string>();
    std::optional<std::size_t> hit, same_name;
    for (std::size_t k = 0; k < all.size() && !hit; ++k)
      if (!used[k] && all[k].filename() == name) (digest[k] == sha ? hit : same_name) = k;
    if (!hit && same_name)
      throw UsageError("dictionary training image " + all[*same_name].string() + " has changed since the dictionary was trained");
    if (!hit) throw UsageError("dictionary training image " + name + " not found in its image_sources");
    used[*hit] = true;
    out.push_back(all[*hit]);
  }
  return out;
}

Eigen::MatrixXd sample_training_patches(const std::vector<fs::path>& images, const DictionaryTrainingOptions& opt) {
  if (images.empty()) throw UsageError("dictionary training: no images");
  const std::vector<Image> rgb = read_training_images(images, opt.photo_values);
  for (std::size_t i = 0; i < rgb.size(); ++i)
    if (rgb[i].width < opt.patch || rgb[i].height < opt.patch) throw UsageError(images[i].string() + ": smaller than one patch");
  const int p = opt.patch, dim = 3 * p * p;
  Eigen::MatrixXd x(dim, opt.samples);
  Rng rng(opt.seed);
  int got = 0;
  long tries = 0;
  while (got < opt.samples) {
    if (++tries > 50L * opt.samples) throw UsageError("dictionary training: too few textured patches in the images");
    const Image& im = rgb[rng.below(rgb.size())];
    const int x0 = static_cast<int>(rng.below(im.width - p + 1)), y0 = static_cast<int>(rng.below(im.height - p + 1));
    Eigen::MatrixXd v = extract_patches(im, {{x0, y0}}, p);
    remove_channel_dc(v, 3);
    if (std::sqrt(v.squaredNorm() / dim) < opt.min_patch_std) continue;
    x.col(got++) = v.col(0);
  }
  return x;
}

std::vector<double> atom_spectral_spread(const Eigen::MatrixXd& atoms, int p, int channels) {
  std::vector<double> spread(atoms.cols());
  for (Eigen::Index k = 0; k < atoms.cols(); ++k) {
    double num = 0, den = 0;
    for (int c = 0; c < channels; ++c)
      for (int v = 0; v < p; ++v)
        for (int u = 0; u < p; ++u) {
          std::complex<double> s = 0;
          for (int y = 0; y < p; ++y)
            for (int x = 0; x < p; ++x)
              s += atoms((c * p + y) * p + x, k) * std::polar(1.0, -2 * M_PI * (double(u * x) + double(v * y)) / p);
          const double fu = (u <= p / 2 ? u : u - p) / double(p), fv = (v <= p / 2 ? v : v - p) / double(p);
          num += std::norm(s) * (fu * fu + fv * fv);
          den += std::norm(s);
        }
    spread[k] = den > 0 ? num / den : 0;
  }
  return spread;
}

std::vector<int> lowest_frequency_atoms(const Eigen::MatrixXd& atoms, int p, int channels, int keep) {
  const auto s = atom_spectral_spread(atoms, p, channels);
  std::vector<int> idx(s.size());
  std::iota(idx.begin(), idx.end(), 0);
  std::stable_sort(idx.begin(), idx.end(), [&](int a, int b) { return s[a] < s[b]; });
  idx.resize(std::min<std::size_t>(idx.size(), std::max(0, keep)));
  return idx;
}

Dictionary train_dictionary(const std::vector<fs::path>& images, const DictionaryTrainingOptions& opt,
                            KsvdReport* report) {
  if (opt.atoms > opt.trained_atoms) throw UsageError("dictionary: atoms must be <= trained_atoms");
  const Eigen::MatrixXd x = sample_training_patches(images, opt);
  KsvdOptions ko = opt.ksvd;
  ko.atoms = opt.trained_atoms;
  KsvdReport rep;
  const Eigen::MatrixXd full = ksvd(x, ko, &rep);
  const auto keep = lowest_frequency_atoms(full, opt.patch, 3, opt.atoms);
  Dictionary d;
  d.patch = opt.patch;
  d.atoms.resize(full.rows(), keep.size());
  for (std::size_t j = 0; j < keep.size(); ++j) d.atoms.col(j) = full.col(keep[j]);
  // Re-centre each channel (K-SVD keeps atoms in the span of DC-free signals, so this is round-off)
  // and renormalise.
  remove_channel_dc(d.atoms, 3);
  normalise_columns(d.atoms);
  nlohmann::json src = nlohmann::json::array();
  for (const auto& f : images) src.push_back({{"file", f.filename().string()}, {"sha256", sha256_file(f)}});
  d.provenance = {{"sources", src},
                  {"patch", opt.patch},
                  {"samples", opt.samples},
                  {"trained_atoms", opt.trained_atoms},
                  {"atoms", opt.atoms},
                  {"min_patch_std", opt.min_patch_std},
                  {"seed", opt.seed},
                  {"ksvd", {{"iterations", ko.iterations}, {"sparsity", ko.sparsity}, {"exact_update", ko.exact_update},
                            {"duplicate_cosine", ko.duplicate_cosine}, {"seed", ko.seed}}},
                  {"rmse_per_iteration", rep.rmse},
                  {"rmse_after_update", rep.rmse_after_update},
                  {"replaced_per_iteration", rep.replaced},
                  {"training_seconds", rep.seconds},
                  {"space", opt.photo_values ? "photograph values (no sRGB decoding), per-channel DC removed"
                                             : "linear RGB, per-channel DC removed"}};
  if (opt.photo_values) d.provenance["photo_encoding"] = "values";  // absent otherwise: older dictionaries keep their bytes
  if (report) *report = rep;
  return d;
}

fs::path default_dictionary_dir() { return models_dir() / "sparse" / "natural-192"; }

void save_dictionary(const Dictionary& d, const fs::path& dir) {
  fs::create_directories(dir);
  std::vector<float> v(d.atoms.size());
  for (Eigen::Index k = 0; k < d.atoms.cols(); ++k)  // row-major [K, dim]: one atom per row
    for (Eigen::Index i = 0; i < d.atoms.rows(); ++i) v[k * d.atoms.rows() + i] = static_cast<float>(d.atoms(i, k));
  write_npy(dir / "dictionary.npy", make_npy(NpyType::F32, {d.atoms.cols(), d.atoms.rows()}, v));
  nlohmann::json j = d.provenance;
  j["patch"] = d.patch;
  j["channels"] = d.channels;
  j["layout"] = "dictionary.npy: float32 [atoms, channels*patch*patch], index (c*patch + y)*patch + x";
  j["dictionary_sha256"] = sha256_file(dir / "dictionary.npy");
  write_text_atomic(dir / "dictionary.json", j.dump(1) + "\n");
}

Dictionary load_dictionary(const fs::path& dir) {
  const fs::path meta = dir / "dictionary.json", arr = dir / "dictionary.npy";
  if (!fs::exists(meta) || !fs::exists(arr))
    throw UsageError("dictionary " + dir.string() + ": expected dictionary.json and dictionary.npy (train one with "
                     "`phasebench sparse train`)");
  Dictionary d;
  d.dir = dir;
  d.provenance = load_json_file(meta.string());  // a corrupt file is named, not a raw parser message
  try {
    d.patch = d.provenance.at("patch").get<int>();
    d.channels = d.provenance.at("channels").get<int>();
  } catch (const nlohmann::json::exception& e) {
    throw UsageError("dictionary " + meta.string() + ": " + e.what());
  }
  if (d.provenance.contains("dictionary_sha256") && d.provenance["dictionary_sha256"] != sha256_file(arr))
    throw UsageError("dictionary " + dir.string() + ": dictionary.npy does not match the SHA-256 in dictionary.json");
  const NpyArray a = read_npy(arr);
  const int dim = d.channels * d.patch * d.patch;
  if (a.type != NpyType::F32 || a.shape.size() != 2 || a.shape[1] != dim)
    throw UsageError(arr.string() + ": expected float32 [atoms, " + std::to_string(dim) + "]");
  d.atoms.resize(dim, a.shape[0]);
  for (Eigen::Index k = 0; k < a.shape[0]; ++k)
    for (int i = 0; i < dim; ++i) d.atoms(i, k) = a.as<float>()[k * dim + i];
  normalise_columns(d.atoms);  // float32 storage: back to unit norm in double
  return d;
}

}  // namespace phasebench::sparse
