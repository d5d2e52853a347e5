#include "phasebench/benchmark/method.h"

#include <opencv2/core.hpp>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <optional>
#include <sstream>

#include "phasebench/core/atomic_file.h"
#include "phasebench/core/error.h"
#include "phasebench/core/image_io.h"
#include "phasebench/core/json_fields.h"
#include "phasebench/core/shell.h"
#include "phasebench/methods/lista/fixed_point.h"
#include "phasebench/methods/lista/restore.h"
#include "phasebench/methods/fcn/network.h"
#include "phasebench/methods/sparse/depth.h"
#include "phasebench/methods/sparse/edof.h"
#include "phasebench/simulate/sensor.h"

namespace phasebench::bench {
namespace fs = std::filesystem;
using nlohmann::json;

std::string to_string(Task t) { return t == Task::Restore ? "restore" : "depth"; }
Task parse_task(const std::string& s) {
  if (s == "restore") return Task::Restore;
  if (s == "depth") return Task::Depth;
  throw UsageError("task: expected restore or depth, got \"" + s + "\"");
}

double median_psi(const Image& psi) {
  std::vector<float> v;
  for (float x : psi.data)
    if (std::isfinite(x)) v.push_back(x);
  if (v.empty()) throw UsageError("Psi-told method: the ground-truth Psi map has no finite value");
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

namespace {
// Reads the allowed fields of a method spec; anything else is an error naming it.
void check_fields(const json& spec, const std::vector<std::string>& allowed) {
  for (auto it = spec.begin(); it != spec.end(); ++it) {
    if (it.key() == "method" || it.key() == "id") continue;
    if (std::find(allowed.begin(), allowed.end(), it.key()) == allowed.end())
      throw UsageError("methods[" + spec.value("id", spec.value("method", std::string("?"))) + "]." + it.key() +
                       ": unknown option for method " + spec.value("method", std::string("?")));
  }
}

class Demosaic : public Method {
 public:
  explicit Demosaic(std::string id) : id_(std::move(id)) {}
  std::string id() const override { return id_; }
  Task task() const override { return Task::Restore; }
  void prepare(const simulate::CameraConfig& c, const simulate::Optics&) override { cfa_ = c.sensor.cfa; }
  MethodOutput run(const MethodInput& in) override { return {simulate::demosaic(in.raw, cfa_), {}}; }

 private:
  std::string id_;
  simulate::Cfa cfa_ = simulate::Cfa::RGGB;
};

// Demosaic, then per-channel Wiener deconvolution with the PSF at the image's true (median) Psi:
// X = conj(H) Y / (|H|^2 + NSR), NSR = sigma^2 / var(channel) (white signal, white noise).
class WienerPsi : public Method {
 public:
  explicit WienerPsi(std::string id) : id_(std::move(id)) {}
  std::string id() const override { return id_; }
  Task task() const override { return Task::Restore; }
  bool told_psi() const override { return true; }
  void prepare(const simulate::CameraConfig& c, const simulate::Optics& o) override {
    cfg_ = c;
    optics_ = &o;
  }
  MethodOutput run(const MethodInput& in) override {
    if (!in.psi_truth) throw Error(id_ + ": needs the true Psi");
    const double psi = median_psi(*in.psi_truth);
    Image rgb = simulate::demosaic(in.raw, cfg_.sensor.cfa);
    const double sigma = cfg_.sensor.noise.awgn_sigma_dn / 255.0;
    for (int c = 0; c < 3; ++c) {
      const simulate::Kernel k = optics_->channel_psf(c, psi);
      const int r = k.size / 2, w = rgb.width, h = rgb.height;
      cv::Mat img(h, w, CV_32F, rgb.plane(c)), padded;
      cv::copyMakeBorder(img, padded, r, r, r, r, cv::BORDER_REFLECT_101);
      const int W = cv::getOptimalDFTSize(padded.cols), H = cv::getOptimalDFTSize(padded.rows);
      cv::Mat canvas = cv::Mat::zeros(H, W, CV_64F), kern = cv::Mat::zeros(H, W, CV_64F);
      padded.convertTo(canvas(cv::Rect(0, 0, padded.cols, padded.rows)), CV_64F);
      // The kernel centred at the origin (wrapped), so the product is a convolution without shift.
      for (int y = 0; y < k.size; ++y)
        for (int x = 0; x < k.size; ++x) kern.at<double>((y - r + H) % H, (x - r + W) % W) = k.at(x, y);
      cv::Scalar mu, sd;
      cv::meanStdDev(img, mu, sd);
      const double nsr = sigma * sigma / std::max(1e-12, sd[0] * sd[0]);
      cv::Mat fy, fh;
      cv::dft(canvas, fy, cv::DFT_COMPLEX_OUTPUT);
      cv::dft(kern, fh, cv::DFT_COMPLEX_OUTPUT);
      for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
          auto& Y = fy.at<cv::Vec2d>(y, x);
          const auto& Hk = fh.at<cv::Vec2d>(y, x);
          const double den = Hk[0] * Hk[0] + Hk[1] * Hk[1] + nsr;
          const double re = (Hk[0] * Y[0] + Hk[1] * Y[1]) / den, im = (Hk[0] * Y[1] - Hk[1] * Y[0]) / den;
          Y = {re, im};
        }
      cv::Mat out;
      cv::idft(fy, out, cv::DFT_REAL_OUTPUT | cv::DFT_SCALE);
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
          rgb.at(x, y, c) = static_cast<float>(std::clamp(out.at<double>(y + r, x + r), 0.0, 1.0));
    }
    return {rgb, {}};
  }

 private:
  std::string id_;
  simulate::CameraConfig cfg_;
  const simulate::Optics* optics_ = nullptr;
};

class Omp : public Method {
 public:
  Omp(std::string id, bool told, const json& spec) : id_(std::move(id)), told_(told) {
    check_fields(spec, {"psis", "stride", "max_atoms", "dictionary"});
    psis_ = spec.value("psis", std::vector<double>{0, 4, 8});
    eo_.stride = spec.value("stride", 2);
    eo_.max_atoms = spec.value("max_atoms", 8);
    dict_dir_ = spec.value("dictionary", sparse::default_dictionary_dir().string());
    if (eo_.stride < 1) throw UsageError("methods[" + id_ + "].stride: must be >= 1");
  }
  std::string id() const override { return id_; }
  Task task() const override { return Task::Restore; }
  bool told_psi() const override { return told_; }
  json describe() const override {
    json j = Method::describe();
    j["stride"] = eo_.stride;
    j["max_atoms"] = eo_.max_atoms;
    j["dictionary"] = dict_dir_;
    if (!told_) j["psis"] = psis_;
    return j;
  }
  void prepare(const simulate::CameraConfig& c, const simulate::Optics& o) override {
    sharp_ = sparse::load_dictionary(dict_dir_);
    context_ = sparse::context_from_dictionary(sharp_);
    optics_ = &o;
    eo_.noise_sigma_dn = c.sensor.noise.awgn_sigma_dn;
    if (!told_) {
      sparse::MultiFocusOptions mo;
      mo.psis = psis_;
      mo.context = context_;
      blind_ = std::make_unique<sparse::MultiFocusDictionary>(sharp_, o, mo);
    }
  }
  void prepare_item(const MethodInput& in) override {
    if (told_) told_dictionary(in);
  }
  MethodOutput run(const MethodInput& in) override {
    if (!told_) return {sparse::restore_edof(in.raw, *blind_, eo_), {}};
    return {sparse::restore_edof(in.raw, told_dictionary(in), eo_), {}};
  }

 private:
  // Told: the sub-dictionary of the image's median true Psi (rounded to 0.1), built once per value.
  const sparse::MultiFocusDictionary& told_dictionary(const MethodInput& in) {
    if (!in.psi_truth) throw Error(id_ + ": needs the true Psi");
    const double psi = std::round(median_psi(*in.psi_truth) * 10) / 10;
    auto it = told_dicts_.find(psi);
    if (it == told_dicts_.end()) {
      sparse::MultiFocusOptions mo;
      mo.psis = {psi};
      mo.context = context_;
      it = told_dicts_.emplace(psi, std::make_unique<sparse::MultiFocusDictionary>(sharp_, *optics_, mo)).first;
    }
    return *it->second;
  }
  std::string id_;
  bool told_;
  std::vector<double> psis_;
  sparse::EdofOptions eo_;
  std::string dict_dir_;
  sparse::Dictionary sharp_;
  sparse::ContextTraining context_;
  const simulate::Optics* optics_ = nullptr;
  std::unique_ptr<sparse::MultiFocusDictionary> blind_;
  std::map<double, std::unique_ptr<sparse::MultiFocusDictionary>> told_dicts_;
};

class SparseDepthMethod : public Method {
 public:
  SparseDepthMethod(std::string id, const json& spec) : id_(std::move(id)) {
    check_fields(spec, {"psis", "stride", "dictionary"});
    psis_ = spec.value("psis", std::vector<double>{-4, -3, -2, -1, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10});
    so_.stride = spec.value("stride", 4);
    dict_dir_ = spec.value("dictionary", sparse::default_dictionary_dir().string());
  }
  std::string id() const override { return id_; }
  Task task() const override { return Task::Depth; }
  void prepare(const simulate::CameraConfig& c, const simulate::Optics& o) override {
    const sparse::Dictionary d = sparse::load_dictionary(dict_dir_);
    sparse::MultiFocusOptions mo;
    mo.psis = psis_;
    mo.context = sparse::context_from_dictionary(d);
    dict_ = std::make_unique<sparse::MultiFocusDictionary>(d, o, mo);
    so_.noise_sigma_dn = c.sensor.noise.awgn_sigma_dn;
  }
  MethodOutput run(const MethodInput& in) override { return {{}, sparse::estimate_sparse_depth(in.raw, *dict_, so_).psi}; }

 private:
  std::string id_;
  std::vector<double> psis_;
  sparse::SparseDepthOptions so_;
  std::string dict_dir_;
  std::unique_ptr<sparse::MultiFocusDictionary> dict_;
};

class ConstantPsi : public Method {
 public:
  ConstantPsi(std::string id, const json& spec) : id_(std::move(id)) {
    check_fields(spec, {"psi"});
    if (spec.contains("psi")) psi_ = spec["psi"].get<double>();
  }
  std::string id() const override { return id_; }
  Task task() const override { return Task::Depth; }
  void prepare(const simulate::CameraConfig& c, const simulate::Optics&) override {
    if (!psi_) psi_ = 0.5 * (c.psi_min + c.psi_max);  // the middle of the working range
  }
  MethodOutput run(const MethodInput& in) override {
    return {{}, Image(in.raw.width, in.raw.height, {"Psi"}, static_cast<float>(*psi_))};
  }

 private:
  std::string id_;
  std::optional<double> psi_;
};

// The external protocol: COMMAND... --task T --raw IN.png --camera CAMERA.json --out OUT [--psi V].
// Restore writes OUT = rgb.exr (linear RGB); depth writes OUT = psi.exr (channel Psi). Exit 0.
class External : public Method {
 public:
  External(std::string id, const json& spec) : id_(std::move(id)) {
    check_fields(spec, {"command", "task", "told_psi", "descriptor"});
    json s = spec;
    if (spec.contains("descriptor")) {  // a JSON descriptor file: {"id", "task", "command", "told_psi"}
      const fs::path f = spec["descriptor"].get<std::string>();
      s = json::parse(read_text_file(f));
      base_ = f.parent_path();
      if (id_.empty()) id_ = s.at("id").get<std::string>();
    }
    if (!s.contains("command") || !s["command"].is_array() || s["command"].empty())
      throw UsageError("methods[" + id_ + "].command: a non-empty array of strings is required");
    for (const auto& a : s["command"]) command_.push_back(a.get<std::string>());
    task_ = parse_task(s.value("task", std::string("restore")));
    told_ = s.value("told_psi", false);
  }
  std::string id() const override { return id_; }
  Task task() const override { return task_; }
  bool told_psi() const override { return told_; }
  json describe() const override {
    json j = Method::describe();
    j["external_command"] = command_;
    return j;
  }
  void prepare(const simulate::CameraConfig& c, const simulate::Optics&) override { camera_ = c.to_json(); }
  MethodOutput run(const MethodInput& in) override {
    fs::create_directories(in.scratch);
    const fs::path raw = in.scratch / "raw.png", cam = in.scratch / "camera.json";
    const fs::path out = in.scratch / (task_ == Task::Restore ? "rgb.exr" : "psi.exr");
    write_image(raw, in.raw, {PixelType::UInt16});
    write_text_atomic(cam, camera_.dump(1));
    fs::remove(out);
    std::string cmd;
    for (std::size_t i = 0; i < command_.size(); ++i) {
      std::string a = command_[i];
      if (i == 0 && !base_.empty() && fs::exists(base_ / a)) a = (base_ / a).string();  // relative to the descriptor
      cmd += shell_quote(a) + " ";
    }
    cmd += "--task " + to_string(task_) + " --raw " + shell_quote(raw.string()) + " --camera " + shell_quote(cam.string()) + " --out " +
           shell_quote(out.string());
    if (told_) {
      if (!in.psi_truth) throw Error(id_ + ": needs the true Psi");
      std::ostringstream v;
      v.precision(17);
      v << median_psi(*in.psi_truth);
      cmd += " --psi " + v.str();
    }
    cmd += " > " + shell_quote((in.scratch / "log.txt").string()) + " 2>&1";
    const int rc = std::system(cmd.c_str());
    if (rc != 0 || !fs::exists(out))
      throw Error("external method " + id_ + " failed (exit " + std::to_string(WEXITSTATUS(rc)) + "), see " +
                  (in.scratch / "log.txt").string());
    MethodOutput o;
    if (task_ == Task::Restore) {
      o.rgb = read_image(out, ReadOptions{{"R", "G", "B"}});
    } else {
      o.psi = read_scalar_map(out, {"Psi", "Y", "R"});
    }
    return o;
  }

 private:
  std::string id_;
  std::vector<std::string> command_;
  fs::path base_;
  Task task_ = Task::Restore;
  bool told_ = false;
  json camera_;
};
}  // namespace

// LISTA (methods/lista): a trained network from models/lista (or a folder), float or the FPGA's
// fixed point (calibrated on the image's own patches, untimed).
class Lista : public Method {
 public:
  Lista(std::string id, const json& spec) : id_(std::move(id)) {
    check_fields(spec, {"model", "stride", "fixed_point"});
    model_ = spec.value("model", std::string("t4-blind"));
    ro_.stride = spec.value("stride", 2);
    fixed_ = spec.value("fixed_point", false);
    if (ro_.stride < 2 || ro_.stride % 2) throw UsageError("methods[" + id_ + "].stride: LISTA needs an even stride");
  }
  std::string id() const override { return id_; }
  Task task() const override { return Task::Restore; }
  json describe() const override {
    json j = Method::describe();
    j["model"] = dir_.empty() ? model_ : dir_.string();
    j["stride"] = ro_.stride;
    j["fixed_point"] = fixed_;
    if (net_) j["layers"] = net_->layers(), j["code_size"] = net_->code_size();
    return j;
  }
  void prepare(const simulate::CameraConfig& c, const simulate::Optics&) override {
    dir_ = model_.find('/') == std::string::npos ? lista::default_models_dir() / model_ : fs::path(model_);
    net_ = std::make_unique<lista::Network>(lista::load_network(dir_));
    cfa_ = c.sensor.cfa;
  }
  void prepare_item(const MethodInput& in) override {
    if (!fixed_) return;
    fixed_net_ = std::make_unique<lista::FixedPointNetwork>(*net_, lista::calibration_patches(in.raw, net_->patch, cfa_));
  }
  MethodOutput run(const MethodInput& in) override {
    if (!fixed_) return {lista::restore_lista(in.raw, *net_, cfa_, ro_), {}};
    const lista::FixedPointNetwork& q = *fixed_net_;
    return {lista::restore_lista(in.raw, *net_, cfa_, ro_, nullptr, [&q](const Eigen::MatrixXf& y) { return q.forward(y); }), {}};
  }

 private:
  std::string id_, model_;
  fs::path dir_;
  bool fixed_ = false;
  lista::RestoreOptions ro_;
  simulate::Cfa cfa_ = simulate::Cfa::RGGB;
  std::unique_ptr<lista::Network> net_;
  std::unique_ptr<lista::FixedPointNetwork> fixed_net_;
};

// FCN depth (methods/fcn): a trained model from models/fcn (or a folder), continuous or discrete
// Psi. The model is trained for one mask (its camera.json), so it scores only sets imaged with it.
class Fcn : public Method {
 public:
  Fcn(std::string id, const json& spec) : id_(std::move(id)) {
    check_fields(spec, {"model", "output"});
    model_ = spec.value("model", std::string("default"));
    const std::string o = spec.value("output", std::string("continuous"));
    if (o != "continuous" && o != "discrete") throw UsageError("methods[" + id_ + "].output: expected continuous or discrete");
    out_ = o == "continuous" ? fcn::Output::Continuous : fcn::Output::Discrete;
  }
  std::string id() const override { return id_; }
  Task task() const override { return Task::Depth; }
  json describe() const override {
    json j = Method::describe();
    j["model"] = dir_.empty() ? model_ : dir_.string();
    j["output"] = out_ == fcn::Output::Continuous ? "continuous" : "discrete";
    return j;
  }
  std::string unsuitable(const simulate::CameraConfig& c) const override {
    const fcn::DepthModel& m = load();
    if (c.mask.radii != m.camera.mask.radii || c.mask.phases_rad != m.camera.mask.phases_rad || c.focus_distance_m != m.camera.focus_distance_m ||
        c.sensor.cfa != m.camera.sensor.cfa)
      return "trained for another mask or focus (" + (dir_ / "camera.json").string() + ")";
    return {};
  }
  void prepare(const simulate::CameraConfig&, const simulate::Optics&) override { load(); }
  MethodOutput run(const MethodInput& in) override { return {{}, fcn::estimate_depth(*model_obj_, in.raw, out_).psi}; }

 private:
  const fcn::DepthModel& load() const {
    if (!model_obj_) {
      dir_ = model_.find('/') == std::string::npos ? fcn::default_model_dir().parent_path() / model_ : fs::path(model_);
      model_obj_ = std::make_unique<fcn::DepthModel>(fcn::load_model(dir_));
    }
    return *model_obj_;
  }
  std::string id_, model_;
  mutable fs::path dir_;
  fcn::Output out_ = fcn::Output::Continuous;
  mutable std::unique_ptr<fcn::DepthModel> model_obj_;
};

std::vector<std::string> builtin_method_names() {
  return {"demosaic", "omp", "omp-psi", "lista", "fcn", "wiener-psi", "sparse-depth", "constant-psi", "external"};
}

std::unique_ptr<Method> make_method(const json& spec) {
  if (!spec.is_object() || !spec.contains("method") || !spec["method"].is_string())
    throw UsageError("methods[]: each entry needs \"method\" (one of demosaic, omp, omp-psi, lista, fcn, wiener-psi, "
                     "sparse-depth, constant-psi, external)");
  const std::string m = spec["method"];
  const std::string id = spec.value("id", m == "external" ? std::string() : m);
  if (m == "demosaic") {
    check_fields(spec, {});
    return std::make_unique<Demosaic>(id);
  }
  if (m == "wiener-psi") {
    check_fields(spec, {});
    return std::make_unique<WienerPsi>(id);
  }
  if (m == "omp") return std::make_unique<Omp>(id, false, spec);
  if (m == "omp-psi") return std::make_unique<Omp>(id, true, spec);
  if (m == "lista") return std::make_unique<Lista>(id, spec);
  if (m == "fcn") return std::make_unique<Fcn>(id, spec);
  if (m == "sparse-depth") return std::make_unique<SparseDepthMethod>(id, spec);
  if (m == "constant-psi") return std::make_unique<ConstantPsi>(id, spec);
  if (m == "external") return std::make_unique<External>(id, spec);
  throw UsageError("methods[].method: unknown method \"" + m + "\"");
}

}  // namespace phasebench::bench
