// Registers omp, omp-psi and sparse-depth (methods/sparse). Defaults come from the options structs.
#include "phasebench/methods/sparse/methods.h"

#include <cmath>
#include <map>

#include "phasebench/core/error.h"
#include "phasebench/core/paths.h"
#include "phasebench/methods/sparse/decoder.h"
#include "phasebench/methods/sparse/depth.h"
#include "phasebench/methods/sparse/edof.h"

namespace phasebench::sparse {
using namespace methods;
using nlohmann::json;

std::vector<double> default_depth_psis() { return {-4, -3, -2, -1, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10}; }

namespace {
// What every sparse method reads: the dictionary and how its atoms are blurred.
struct DictionaryChoice {
  std::filesystem::path dir;
  bool context = true;  // learned context blur (else zero-context)
  bool predict_dc = false;  // "dc": "predicted" (MultiFocusOptions::predict_dc), restore methods only
  double min_norm = MultiFocusOptions{}.min_norm;  // "min_norm": blurred atoms weaker than this are dropped
  static DictionaryChoice read(JsonFields& o, bool restore = true) {
    DictionaryChoice d;
    d.dir = o.has("dictionary") ? std::filesystem::path(o.string("dictionary")) : default_dictionary_dir();
    if (!o.has("dictionary")) o.raw("dictionary");
    d.context = o.string("atom_blur", {"context", "zero"}, "context") == "context";
    if (restore) d.predict_dc = o.string("dc", {"raw", "predicted"}, "raw") == "predicted";
    d.min_norm = o.number("min_norm", 1e-6, 0.5, d.min_norm);
    return d;
  }
  json describe() const {
    json j = {{"dictionary", repo_relative(dir)}, {"atom_blur", context ? "context" : "zero"}};
    if (predict_dc) j["dc"] = "predicted";  // listed only when set, so the default's record stays as it was
    if (min_norm != MultiFocusOptions{}.min_norm) j["min_norm"] = min_norm;
    return j;
  }
  MultiFocusOptions options(std::vector<double> psis, const ContextTraining& ctx) const {
    MultiFocusOptions mo;
    mo.psis = std::move(psis);
    mo.context = ctx;
    mo.predict_dc = predict_dc;
    mo.min_norm = min_norm;
    return mo;
  }
  Dictionary load(ContextTraining* context_out) const {
    Dictionary d = load_dictionary(dir);
    if (context) *context_out = context_from_dictionary(d);
    return d;
  }
};

json merged(json a, const json& b) {
  a.update(b);
  return a;
}

class Omp : public MethodBase {
 public:
  Omp(std::string id, bool told, std::vector<double> psis, EdofOptions eo, DictionaryChoice dict, bool learned_decoder = false,
      DecoderTraining decoder_training = {})
      : MethodBase(std::move(id), Task::Restore, told,
                   merged(merged(told ? json{{"stride", eo.stride}, {"max_atoms", eo.max_atoms}}
                                      : json{{"psis", psis}, {"stride", eo.stride}, {"max_atoms", eo.max_atoms}},
                                 // listed only when set, so the default's record (and the leaderboards') stays as it was
                                 merged(merged(eo.error_gain != EdofOptions{}.error_gain ? json{{"error_gain", eo.error_gain}} : json::object(),
                                               merged(eo.window_sigma_px != EdofOptions{}.window_sigma_px ? json{{"window_px", eo.window_sigma_px}}
                                                                                                          : json::object(),
                                                      eo.dc_iterations != 0 ? json{{"dc_iterations", eo.dc_iterations}, {"dc_step", eo.dc_step}, {"dc_vote_px", eo.dc_vote_px}}
                                                                            : json::object())),
                                        learned_decoder ? json{{"decoder", "learned"}, {"decoder_psis", decoder_training.psis},
                                                               {"decoder_ridge", decoder_training.ridge},
                                                               {"decoder_holdout", decoder_training.holdout}}
                                                        : json::object())),
                          dict.describe())),
        psis_(std::move(psis)), eo_(eo), dict_(std::move(dict)), learned_decoder_(learned_decoder),
        decoder_training_(std::move(decoder_training)) {}
  void prepare(const simulate::CameraConfig& c, const simulate::Optics& o) override {
    sharp_ = dict_.load(&context_);
    optics_ = &o;
    if (eo_.dc_iterations > 0) psfs_ = std::make_unique<simulate::PsfCache>(o);
    eo_.noise_sigma_dn = c.sensor.noise.awgn_sigma_dn;
    if (!told_) {
      blind_ = std::make_unique<MultiFocusDictionary>(sharp_, o, dict_.options(psis_, context_));
      // The decoder learns from the dictionary's own training images, imaged through this camera.
      if (learned_decoder_) decoder_ = learn_decoder(*blind_, o, context_, eo_, decoder_training_);
    }
  }
  // omp-oracle: the blind pursuit with the DC and/or the codes taken from the truth (EdofOracle).
  void set_oracle(bool dc, bool codes) {
    oracle_.dc = dc;
    oracle_.codes = codes;
  }
  bool oracle() const override { return oracle_.dc || oracle_.codes; }
  json describe() const override {
    json j = MethodBase::describe();
    if (oracle()) {
      j["dc"] = oracle_.dc ? "truth" : "raw";
      j["codes"] = oracle_.codes ? "truth" : "raw";
      j["oracle"] = "blind OMP with the patch DC and/or the codes taken from the truth";
    }
    return j;
  }
  void prepare_item(const MethodInput& in) override {
    if (told_) told_dictionary(in);
  }
  MethodOutput run(const MethodInput& in) override {
    EdofStats st;
    MethodOutput o;
    const MultiFocusDictionary& d = told_ ? told_dictionary(in) : *blind_;
    EdofOracle from_truth = oracle_;
    if (oracle()) {
      if (!in.aif_truth) throw Error(id_ + ": an oracle needs the all-in-focus truth (run it in the harness)");
      from_truth.truth = in.aif_truth;
    }
    o.rgb = restore_edof(in.raw, d, eo_, &st, told_ ? nullptr : decoder_.get(), oracle() ? &from_truth : nullptr, psfs_.get());
    o.stats = {{"psis", d.psis()}, {"patches", st.patches}, {"mean_atoms", st.mean_atoms}, {"sub_usage", st.sub_usage},
               {"dropped_atoms", d.dropped_atoms()}, {"seconds", st.seconds}};
    if (!st.dc_psi_share.empty()) o.stats["dc_psi_share"] = st.dc_psi_share;
    return o;
  }

 private:
  // Told: the sub-dictionary of the image's median true Psi (rounded to 0.1), built once per value.
  const MultiFocusDictionary& told_dictionary(const MethodInput& in) {
    if (!in.psi_truth) throw Error(id_ + ": needs the true Psi");
    const double psi = std::round(median_psi(*in.psi_truth) * 10) / 10;
    auto it = told_dicts_.find(psi);
    if (it == told_dicts_.end()) {
      it = told_dicts_.emplace(psi, std::make_unique<MultiFocusDictionary>(sharp_, *optics_, dict_.options({psi}, context_))).first;
    }
    return *it->second;
  }
  std::vector<double> psis_;
  EdofOptions eo_;
  DictionaryChoice dict_;
  bool learned_decoder_ = false;
  EdofOracle oracle_;
  std::shared_ptr<const LearnedDecoder> decoder_;
  DecoderTraining decoder_training_;
  Dictionary sharp_;
  ContextTraining context_;
  const simulate::Optics* optics_ = nullptr;
  std::unique_ptr<simulate::PsfCache> psfs_;  // DC back-projection only
  std::unique_ptr<MultiFocusDictionary> blind_;
  std::map<double, std::unique_ptr<MultiFocusDictionary>> told_dicts_;
};

class SparseDepthMethod : public MethodBase {
 public:
  SparseDepthMethod(std::string id, std::vector<double> psis, SparseDepthOptions so, DictionaryChoice dict)
      : MethodBase(std::move(id), Task::Depth, false,
                   merged(json{{"psis", psis}, {"stride", so.stride}, {"max_atoms", so.max_atoms}, {"smooth_px", so.smooth_sigma_px},
                               {"min_texture", so.min_texture}},
                          dict.describe())),
        psis_(std::move(psis)), so_(so), dict_(std::move(dict)) {}
  void prepare(const simulate::CameraConfig& c, const simulate::Optics& o) override {
    ContextTraining context;
    const Dictionary d = dict_.load(&context);
    dict_obj_ = std::make_unique<MultiFocusDictionary>(d, o, dict_.options(psis_, context));  // min_norm too
    so_.noise_sigma_dn = c.sensor.noise.awgn_sigma_dn;
  }
  MethodOutput run(const MethodInput& in) override {
    const SparseDepth r = estimate_sparse_depth(in.raw, *dict_obj_, so_);
    MethodOutput o;
    o.psi = r.psi;
    o.confidence = r.confidence;
    o.stats = {{"psis", psis_}, {"filled_fraction", r.filled_fraction}, {"seconds", r.seconds}};
    return o;
  }

 private:
  std::vector<double> psis_;
  SparseDepthOptions so_;
  DictionaryChoice dict_;
  std::unique_ptr<MultiFocusDictionary> dict_obj_;
};

EdofOptions edof_options(JsonFields& o) {
  EdofOptions eo;
  eo.stride = o.integer("stride", 1, 8, eo.stride);
  eo.max_atoms = o.integer("max_atoms", 1, 64, eo.max_atoms);
  eo.error_gain = o.number("error_gain", 0.01, 100, eo.error_gain);
  eo.window_sigma_px = o.number("window_px", 0, 64, eo.window_sigma_px);
  eo.dc_iterations = o.integer("dc_iterations", 0, 50, eo.dc_iterations);
  if (eo.dc_iterations > 0) {
    eo.dc_step = o.number("dc_step", 0.01, 2, eo.dc_step);
    eo.dc_vote_px = o.integer("dc_vote_px", 0, 4096, eo.dc_vote_px);
  }
  return eo;
}
}  // namespace

void register_sparse_methods(Registry& r) {
  r.add("omp", Task::Restore, "blind sparse EDOF: Batch-OMP over the multi-focus Bayer dictionary (Sec. 4.3-4.4)",
        [](const std::string& id, JsonFields& o) {
          auto psis = o.grid("psis", -1000, 1000, MultiFocusOptions{}.psis);
          const EdofOptions eo = edof_options(o);
          const bool learned = o.string("decoder", {"sharp", "learned"}, "sharp") == "learned";
          DecoderTraining dt;
          if (learned) {
            dt.psis = o.grid("decoder_psis", -1000, 1000, dt.psis);
            dt.ridge = o.number("decoder_ridge", 1e-12, 1e6, dt.ridge);
            dt.holdout = o.integer("decoder_holdout", 0, 1000, dt.holdout);
          }
          DictionaryChoice dict = DictionaryChoice::read(o);
          if (learned && !dict.context) throw UsageError(id + ": decoder \"learned\" needs atom_blur \"context\" (its training images)");
          if (learned && dict.predict_dc) throw UsageError(id + ": dc \"predicted\" is for the sharp atoms; a learned decoder learns its own DC");
          return std::make_unique<Omp>(id, false, std::move(psis), eo, std::move(dict), learned, std::move(dt));
        });
  r.add("omp-oracle", Task::Restore,
        "oracle: blind OMP with each patch's DC (\"dc\": \"truth\", the default) and/or its codes (\"codes\": \"truth\", OMP on the true patch "
        "over the sharp atoms) from the truth: what limits the pursuit",
        [](const std::string& id, JsonFields& o) {
          auto psis = o.grid("psis", -1000, 1000, MultiFocusOptions{}.psis);
          const EdofOptions eo = edof_options(o);
          const bool dc = o.string("dc", {"raw", "truth"}, "truth") == "truth";
          const bool codes = o.string("codes", {"raw", "truth"}, "raw") == "truth";
          if (!dc && !codes) throw UsageError(id + ": an omp-oracle takes \"dc\" or \"codes\" from the truth (else it is omp)");
          auto m = std::make_unique<Omp>(id, false, std::move(psis), eo, DictionaryChoice::read(o, false));
          m->set_oracle(dc, codes);
          return m;
        });
  r.add("omp-psi", Task::Restore, "sparse EDOF with the sub-dictionary of the image's median true Psi (told Psi)",
        [](const std::string& id, JsonFields& o) {
          const EdofOptions eo = edof_options(o);
          return std::make_unique<Omp>(id, true, std::vector<double>{}, eo, DictionaryChoice::read(o));
        });
  r.add("sparse-depth", Task::Depth, "depth by dictionary scoring: each patch coded per Psi sub-dictionary (Sec. 4.6)",
        [](const std::string& id, JsonFields& o) {
          SparseDepthOptions so;
          auto psis = o.grid("psis", -1000, 1000, default_depth_psis());
          so.stride = o.integer("stride", 1, 8, so.stride);
          so.max_atoms = o.integer("max_atoms", 1, 256, so.max_atoms);
          so.smooth_sigma_px = o.number("smooth_px", 0, 1000, so.smooth_sigma_px);
          so.min_texture = o.number("min_texture", 0, 1e9, so.min_texture);
          return std::make_unique<SparseDepthMethod>(id, std::move(psis), so, DictionaryChoice::read(o, false));
        });
}

}  // namespace phasebench::sparse
