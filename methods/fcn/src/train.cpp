#include "phasebench/methods/fcn/train.h"

#include <ATen/CPUGeneratorImpl.h>
#include <spdlog/spdlog.h>

#include <Eigen/Dense>
#include <chrono>
#include <functional>
#include <cmath>
#include <numeric>

#include "phasebench/core/atomic_file.h"
#include "phasebench/core/error.h"
#include "phasebench/core/image_io.h"
#include "phasebench/core/json_fields.h"
#include "phasebench/core/npy.h"
#include "phasebench/core/progress.h"
#include "phasebench/core/rng.h"
#include "phasebench/core/sha256.h"
#include "phasebench/simulate/dataset.h"

namespace phasebench::fcn {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::vector<std::int64_t> shuffled(std::size_t n, std::uint64_t seed) {
  std::vector<std::int64_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  Rng rng(seed);
  for (std::size_t i = n; i > 1; --i) std::swap(order[i - 1], order[rng.below(i)]);
  return order;
}

torch::Tensor image_tensor(const Image& img, int c = 0) {
  return torch::from_blob(const_cast<float*>(img.plane(c)), {1, 1, img.height, img.width}, torch::kFloat32).clone();
}

// Class index of each Psi (nearest class centre); -100 (ignored) where the truth does not count.
torch::Tensor class_targets(const torch::Tensor& psi, const torch::Tensor& valid, const std::vector<double>& cp) {
  const double lo = cp.front(), step = (cp.back() - cp.front()) / double(cp.size() - 1);
  torch::Tensor k = ((psi - lo) / step).round().clamp(0, double(cp.size() - 1)).to(torch::kInt64);
  return torch::where(valid > 0.5, k, torch::full_like(k, -100));
}

void save_checkpoint(const fs::path& path, torch::nn::Module& net, torch::optim::Optimizer& optim, const json& state,
                     torch::nn::Module* optics = nullptr) {
  fs::create_directories(path.parent_path());
  torch::serialize::OutputArchive out, oout;
  net.save(out);
  optim.save(oout);
  out.write("optimizer", oout);
  if (optics) {
    torch::serialize::OutputArchive mo;
    optics->save(mo);
    out.write("optics", mo);
  }
  const fs::path tmp = path.string() + ".tmp";
  out.save_to(tmp.string());
  fs::rename(tmp, path);
  write_text_atomic(path.string() + ".json", state.dump(1) + "\n");
}

// What a stage trains on, recorded in its checkpoints: the key holds only the schedule and the
// count, and a work folder is named by the spec name alone, so without it a run on another set of
// the same size (a learning-curve point of another recipe, a re-rendered scene set) would resume
// weights trained on the old data.
std::string data_digest(const std::vector<torch::Tensor>& tensors) {
  Sha256 h;
  for (const torch::Tensor& t : tensors) {
    const torch::Tensor c = t.contiguous();
    h.update(c.data_ptr(), std::size_t(c.numel()) * c.element_size());
  }
  return h.hex_digest();
}

// Loads a checkpoint written by save_checkpoint if its key and data match; returns its state or
// null. A checkpoint written before the data digest was recorded (no "data") is trusted.
json load_checkpoint(const fs::path& path, const std::string& key, const std::string& data, torch::nn::Module& net,
                     torch::optim::Optimizer& optim, torch::nn::Module* optics = nullptr) {
  const fs::path js = path.string() + ".json";
  if (path.empty() || !fs::exists(path) || !fs::exists(js)) return nullptr;
  json state = load_json_file(js.string());
  if (state.value("key", std::string()) != key) {
    spdlog::warn("checkpoint {} belongs to another run; starting afresh", path.string());
    return nullptr;
  }
  if (state.contains("data") && state.at("data") != data) {
    spdlog::warn("checkpoint {} was trained on other data (same schedule and size); starting afresh", path.string());
    return nullptr;
  }
  torch::serialize::InputArchive in, oin;
  in.load_from(path.string());
  net.load(in);
  in.read("optimizer", oin);
  try {
    optim.load(oin);
  } catch (const c10::Error&) {  // an older network layout: the weights fit, the moments do not
    spdlog::warn("checkpoint {}: optimizer state does not fit this network; continuing with fresh moments", path.string());
  }
  if (optics) {
    torch::serialize::InputArchive mo;
    in.read("optics", mo);
    optics->load(mo);
  }
  return state;
}

std::string key_of(const json& j) { return sha256_hex(j.dump()); }
}  // namespace

// ---------------------------------------------------------------- spec

FcnTrainSpec parse_fcn_train_spec(const json& j) {
  if (!j.is_object()) throw ConfigError("FCN training spec: expected a JSON object");
  JsonFields f(j, "");
  FcnTrainSpec s;
  s.name = f.string("name");
  if (s.name.empty() || s.name.find('/') != std::string::npos) config_fail("name", "must be a non-empty folder name");
  s.camera = simulate::load_camera(f.string("camera", {}, std::string("thesis-kowa")));
  s.seed = std::uint64_t(f.integer("seed", 0, 1 << 30, 1));
  s.threads = f.integer("threads", 1, 256, 1);
  if (const json* n = f.raw("network")) s.network = NetSpec::from_json(*n);
  else s.network = NetSpec::from_json(json::object());
  if (auto o = f.object("optics")) {
    s.optics.kernel_px = o->integer("kernel_px", 3, 257, 65);
    if (s.optics.kernel_px % 2 == 0) config_fail("optics.kernel_px", "must be odd");
    s.learn_mask = o->boolean("learn_mask", true);
    s.optics.edge_width = o->number("edge_width", 0, 0.2, 0.01);
    if (s.learn_mask && !(s.optics.edge_width > 0)) config_fail("optics.edge_width", "must be > 0 to learn the ring radii");
    s.optics.learn_radii = o->boolean("learn_radii", true);
    o->finish();
  }
  if (!s.learn_mask) {
    s.optics.edge_width = 0;
    s.optics.learn_radii = s.optics.learn_phases = false;
  }
  {
    auto p = f.object("patches", true);
    s.patches = simulate::DatasetRef::read(*p);
    p->finish();
  }
  s.images_spec = f.string("images_spec", {}, std::string());
  s.stages_fcn = f.boolean("fcn_stages", true);
  if (s.stages_fcn && s.images_spec.empty()) config_fail("images_spec", "required unless fcn_stages is false");
  if (auto c = f.object("classifier")) {
    s.classifier.epochs = c->integer("epochs", 1, 10000, 10);
    s.classifier.harden_epochs = c->integer("harden_epochs", 0, 10000, 2);
    s.classifier.batch = c->integer("batch", 1, 1 << 16, 128);
    s.classifier.learning_rate = c->number("learning_rate", 0, 10, 1e-3, true);
    s.classifier.decay = c->number("decay", 0, 1, 0.85, true);
    s.classifier.phase_learning_rate = c->number("phase_learning_rate", 0, 10, 0.02);
    s.classifier.radius_learning_rate = c->number("radius_learning_rate", 0, 1, 2e-3);
    s.classifier.max_steps = std::size_t(c->integer("max_steps", 0, 1 << 30, 0));
    s.classifier.max_contexts = std::size_t(c->integer("max_contexts", 0, 1 << 30, 0));
    c->finish();
  }
  if (auto c = f.object("fcn")) {
    s.fcn.epochs = c->integer("epochs", 0, 10000, 12);
    s.fcn.batch = c->integer("batch", 1, 1024, 8);
    s.fcn.crop_px = c->integer("crop_px", 32, 4096, 128);
    if (s.fcn.crop_px % kStride) config_fail("fcn.crop_px", "must be a multiple of 16");
    s.fcn.crops_per_item = c->integer("crops_per_item", 1, 10000, 8);
    s.fcn.learning_rate = c->number("learning_rate", 0, 10, 5e-4, true);
    s.fcn.decay = c->number("decay", 0, 1, 0.9, true);
    s.fcn.max_steps = std::size_t(c->integer("max_steps", 0, 1 << 30, 0));
    s.fcn.balance_classes = c->boolean("balance_classes", true);
    s.fcn.targets = c->string("targets", {"one-hot", "two-hot"}, std::string("one-hot"));
    c->finish();
  }
  if (auto c = f.object("continuous")) {
    s.continuous.epochs = c->integer("epochs", 0, 10000, 6);
    s.continuous.loss = c->string("loss", {"l1", "l2"}, std::string("l1"));
    s.continuous.learning_rate = c->number("learning_rate", 0, 10, 1e-3, true);
    s.continuous.pretrained_factor = c->number("pretrained_factor", 0, 1, 0.01);
    s.continuous.class_loss_weight = c->number("class_loss_weight", 0, 100, 0);
    s.continuous.max_steps = std::size_t(c->integer("max_steps", 0, 1 << 30, 0));
    c->finish();
  }
  f.finish();
  s.resolved = {{"name", s.name},
                {"camera", s.camera.to_json()},
                {"seed", s.seed},
                {"threads", s.threads},
                {"network", s.network.to_json()},
                {"optics", {{"kernel_px", s.optics.kernel_px}, {"learn_mask", s.learn_mask}, {"edge_width", s.optics.edge_width},
                            {"learn_radii", s.optics.learn_radii}}},
                {"patches", {{"dir", s.patches.dir.string()}, {"spec", s.patches.spec.string()}}},
                {"images_spec", s.images_spec.string()},
                {"fcn_stages", s.stages_fcn},
                {"classifier", {{"epochs", s.classifier.epochs}, {"harden_epochs", s.classifier.harden_epochs},
                                {"batch", s.classifier.batch}, {"learning_rate", s.classifier.learning_rate},
                                {"decay", s.classifier.decay}, {"phase_learning_rate", s.classifier.phase_learning_rate},
                                {"radius_learning_rate", s.classifier.radius_learning_rate},
                                {"max_steps", s.classifier.max_steps}, {"max_contexts", s.classifier.max_contexts}}},
                {"fcn", {{"epochs", s.fcn.epochs}, {"batch", s.fcn.batch}, {"crop_px", s.fcn.crop_px},
                         {"crops_per_item", s.fcn.crops_per_item}, {"learning_rate", s.fcn.learning_rate},
                         {"decay", s.fcn.decay}, {"max_steps", s.fcn.max_steps}, {"balance_classes", s.fcn.balance_classes},
                         {"targets", s.fcn.targets}}},
                {"continuous", {{"epochs", s.continuous.epochs}, {"loss", s.continuous.loss},
                                {"learning_rate", s.continuous.learning_rate},
                                {"pretrained_factor", s.continuous.pretrained_factor},
                                {"class_loss_weight", s.continuous.class_loss_weight}, {"max_steps", s.continuous.max_steps}}}};
  return s;
}

FcnTrainSpec load_fcn_train_spec(const fs::path& file) {
  const json j = load_json_file(file.string());  // names the file itself when it is not JSON
  try {
    return parse_fcn_train_spec(j);
  } catch (const ConfigError& e) {
    throw ConfigError(file.string() + ": " + e.what());
  }
}

// ---------------------------------------------------------------- stage 1

PatchContexts load_contexts(const fs::path& dir, const std::string& split, std::size_t max) {
  const fs::path f = dir / "patches" / (split + "_context.npy");
  if (!fs::exists(f))
    throw UsageError(f.string() + ": missing; the FCN needs a patches set built with \"context_px\" (clean context around each patch)");
  const NpyArray a = read_npy(f);
  if (a.type != NpyType::F32 || a.shape.size() != 4 || a.shape[1] != 3) throw UsageError(f.string() + ": expected float32 [N, 3, S, S]");
  const json m = load_json_file((dir / "manifest.json").string());
  simulate::refuse_evaluation_only_sources(m, "FCN patches set " + dir.string());
  PatchContexts p;
  p.patch_px = m.at("spec").at("patch_px").get<int>();
  const torch::Tensor all = torch::from_blob(const_cast<unsigned char*>(a.bytes.data()), {a.shape[0], 3, a.shape[2], a.shape[3]}, torch::kFloat32);
  if (max && std::int64_t(max) < a.shape[0]) {
    // Evenly spaced, so every source keeps its share (the contexts are stored source by source).
    const torch::Tensor idx = torch::floor(torch::arange(std::int64_t(max), torch::kFloat64) * (double(a.shape[0]) / double(max))).to(torch::kInt64);
    p.contexts = all.index_select(0, idx);
  } else {
    p.contexts = all.clone();
  }
  return p;
}

namespace {
// Images a batch: contexts [B,3,S,S] at classes `labels` through `kernels` [C,3,k,k] -> raw [B,1,P,P].
torch::Tensor image_batch(const torch::Tensor& contexts, const torch::Tensor& labels, const torch::Tensor& kernels, int patch_px,
                          simulate::Cfa cfa, double sigma_dn, torch::Generator& gen) {
  const torch::Tensor k = kernels.index_select(0, labels);
  const torch::Tensor coded = image_contexts(contexts, k, patch_px);
  return sensor_readout(bayer_mosaic(coded, cfa), sigma_dn, 8, gen);
}
}  // namespace

metrics::ConfusionMatrix evaluate_classifier(DepthNet& net, OpticsLayer& optics, const PatchContexts& test, simulate::Cfa cfa,
                                             double sigma_dn, std::uint64_t seed) {
  torch::NoGradGuard ng;
  net->eval();
  const auto& cp = net->spec().class_psi;
  const int C = int(cp.size());
  const torch::Tensor kernels = optics->forward(torch::tensor(cp, torch::kFloat64)).to(torch::kFloat32);
  metrics::ConfusionMatrix cm(C);
  torch::Generator gen = at::detail::createCPUGenerator(seed);
  const std::int64_t n = test.contexts.size(0), B = 256;
  for (int c = 0; c < C; ++c)
    for (std::int64_t lo = 0; lo < n; lo += B) {
      const std::int64_t hi = std::min(n, lo + B);
      const torch::Tensor labels = torch::full({hi - lo}, c, torch::kInt64);
      const torch::Tensor raw = image_batch(test.contexts.slice(0, lo, hi), labels, kernels, test.patch_px, cfa, sigma_dn, gen);
      const torch::Tensor pred = net->patch_logits(raw).argmax(1);
      auto pa = pred.accessor<std::int64_t, 1>();
      for (std::int64_t i = 0; i < pred.size(0); ++i) cm.add(c, int(pa[i]));
    }
  net->train();
  return cm;
}

metrics::ConfusionMatrix evaluate_classifier_on_raws(DepthNet& net, const fs::path& dir, const std::string& split, std::size_t max) {
  torch::NoGradGuard ng;
  net->eval();
  const NpyArray raw = read_npy(dir / "patches" / (split + "_raw.npy"));
  const NpyArray lab = read_npy(dir / "patches" / (split + "_labels.npy"));
  if (raw.type != NpyType::U8) throw UsageError("evaluate_classifier_on_raws: expected 8-bit raws");
  std::int64_t n = raw.shape[0];
  if (max) n = std::min<std::int64_t>(n, std::int64_t(max));
  const torch::Tensor r = torch::from_blob(const_cast<unsigned char*>(raw.bytes.data()), {raw.shape[0], 1, raw.shape[1], raw.shape[2]},
                                           torch::kUInt8);
  metrics::ConfusionMatrix cm(net->spec().classes());
  for (std::int64_t lo = 0; lo < n; lo += 512) {
    const std::int64_t hi = std::min(n, lo + 512);
    const torch::Tensor x = r.slice(0, lo, hi).to(torch::kFloat32) / 255.0;
    const torch::Tensor pred = net->patch_logits(x).argmax(1);
    auto pa = pred.accessor<std::int64_t, 1>();
    for (std::int64_t i = 0; i < pred.size(0); ++i) cm.add(int(lab.as<std::uint8_t>()[lo + i]), int(pa[i]));
  }
  net->train();
  return cm;
}

ClassifierReport train_classifier(DepthNet& net, OpticsLayer& optics, const PatchContexts& train, const PatchContexts& test,
                                  const ClassifierOptions& opt, simulate::Cfa cfa, double sigma_dn, std::uint64_t seed, int epochs,
                                  const fs::path& checkpoint, bool progress) {
  const auto t0 = std::chrono::steady_clock::now();
  const auto& cp = net->spec().class_psi;
  const int C = int(cp.size());
  const torch::Tensor class_psi = torch::tensor(cp, torch::kFloat64);
  std::vector<torch::optim::OptimizerParamGroup> groups;
  groups.emplace_back(net->parameters(), std::make_unique<torch::optim::AdamOptions>(opt.learning_rate));
  const bool learn_phases = optics->phases.requires_grad(), learn_radii = optics->radii.requires_grad();
  if (learn_phases) groups.emplace_back(std::vector<torch::Tensor>{optics->phases}, std::make_unique<torch::optim::AdamOptions>(opt.phase_learning_rate));
  if (learn_radii) groups.emplace_back(std::vector<torch::Tensor>{optics->radii}, std::make_unique<torch::optim::AdamOptions>(opt.radius_learning_rate));
  torch::optim::Adam optim(groups, torch::optim::AdamOptions(opt.learning_rate));
  const std::vector<double> base_lr = {opt.learning_rate, learn_phases ? opt.phase_learning_rate : opt.radius_learning_rate,
                                       opt.radius_learning_rate};
  ClassifierReport rep;
  const std::string key = key_of({{"seed", seed}, {"epochs", epochs}, {"n", train.contexts.size(0)}, {"lr", opt.learning_rate},
                                  {"mask", learn_phases || learn_radii}, {"edge", optics->options().edge_width},
                                  {"radii0", std::vector<double>(optics->mask().radii)}});
  int start = 0;
  const bool learn = learn_phases || learn_radii;
  const std::string data = checkpoint.empty() ? std::string() : data_digest({train.contexts});
  if (json st = load_checkpoint(checkpoint, key, data, *net, optim, learn ? optics.ptr().get() : nullptr); !st.is_null()) {
    start = st.at("epoch").get<int>();
    rep.train_loss = st.at("train_loss").get<std::vector<double>>();
    rep.test_top1 = st.at("test_top1").get<std::vector<double>>();
    rep.mask_history = st.at("mask_history").get<std::vector<json>>();
    rep.steps = st.at("steps").get<std::size_t>();
    rep.seconds = st.value("seconds", 0.0);  // time spent before the resume
    rep.resumed_from_epoch = start;
    spdlog::info("classifier: resuming after epoch {} from {}", start, checkpoint.string());
  }
  const std::int64_t n = train.contexts.size(0);
  const std::size_t pairs = std::size_t(n) * std::size_t(C);
  const std::size_t batches = (pairs + std::size_t(opt.batch) - 1) / std::size_t(opt.batch);
  net->train();
  for (int epoch = start; epoch < epochs; ++epoch) {
    if (opt.max_steps && rep.steps >= opt.max_steps) break;
    for (std::size_t g = 0; g < optim.param_groups().size(); ++g)
      optim.param_groups()[g].options().set_lr(base_lr[std::min<std::size_t>(g, 2)] * std::pow(opt.decay, epoch));
    const std::vector<std::int64_t> order = shuffled(pairs, derive_seed(seed, 100 + std::uint64_t(epoch)));
    torch::Generator gen = at::detail::createCPUGenerator(derive_seed(seed, 200 + std::uint64_t(epoch)));
    Rng rot_rng(derive_seed(seed, 300 + std::uint64_t(epoch)));
    std::unique_ptr<Progress> bar;
    if (progress) bar = std::make_unique<Progress>("classifier epoch " + std::to_string(epoch + 1) + "/" + std::to_string(epochs), batches);
    double sum = 0;
    std::size_t seen = 0;
    for (std::size_t b = 0; b < batches; ++b) {
      if (opt.max_steps && rep.steps >= opt.max_steps) break;
      const std::size_t lo = b * std::size_t(opt.batch), hi = std::min(pairs, lo + std::size_t(opt.batch));
      std::vector<torch::Tensor> ctx;
      std::vector<std::int64_t> lab;
      for (std::size_t i = lo; i < hi; ++i) {
        const std::int64_t ci = order[i] / C, cl = order[i] % C;
        // A quarter turn of the scene before imaging (the PSF is symmetric, the CFA is not turned).
        ctx.push_back(torch::rot90(train.contexts[ci], std::int64_t(rot_rng.below(4)), {1, 2}));
        lab.push_back(cl);
      }
      const torch::Tensor labels = torch::tensor(lab, torch::kInt64);
      optim.zero_grad();
      const torch::Tensor kernels = optics->forward(class_psi).to(torch::kFloat32);
      const torch::Tensor raw = image_batch(torch::stack(ctx), labels, kernels, train.patch_px, cfa, sigma_dn, gen);
      const torch::Tensor loss = torch::nn::functional::cross_entropy(net->patch_logits(raw), labels);
      loss.backward();
      optim.step();
      if (learn) optics->project();
      sum += loss.item<double>() * double(hi - lo);
      seen += hi - lo;
      ++rep.steps;
      if (bar) bar->tick();
    }
    if (bar) bar->finish();
    rep.train_loss.push_back(seen ? sum / double(seen) : 0.0);
    const metrics::ConfusionMatrix cm = evaluate_classifier(net, optics, test, cfa, sigma_dn, derive_seed(seed, 999));
    rep.test_top1.push_back(cm.top1());
    const simulate::RingMask mk = optics->mask();
    rep.mask_history.push_back({{"epoch", epoch + 1}, {"radii", mk.radii}, {"phases_rad", mk.phases_rad}});
    spdlog::info("classifier epoch {}/{}: loss {:.4f}, test top-1 {:.3f}, +-1 {:.3f}{}", epoch + 1, epochs, rep.train_loss.back(),
                 cm.top1(), cm.within(1), learn ? ", mask " + json(mk.radii).dump() + " " + json(mk.phases_rad).dump() : "");
    if (!checkpoint.empty())
      save_checkpoint(checkpoint, *net, optim,
                      {{"key", key}, {"data", data}, {"epoch", epoch + 1}, {"train_loss", rep.train_loss}, {"test_top1", rep.test_top1},
                       {"mask_history", rep.mask_history}, {"steps", rep.steps}, {"seconds", rep.seconds + seconds_since(t0)}},
                      learn ? optics.ptr().get() : nullptr);
  }
  rep.seconds += seconds_since(t0);
  return rep;
}

// ---------------------------------------------------------------- stages 2 and 3

ImageSet load_image_set(const fs::path& dir, const std::string& split) {
  const json m = load_json_file((dir / "manifest.json").string());
  if (split == "train") simulate::refuse_evaluation_only_sources(m, "FCN images set " + dir.string());
  ImageSet s;
  for (const auto& it : m.at("items")) {
    if (it.at("split").get<std::string>() != split) continue;
    const fs::path d = dir / "items" / it.at("id").get<std::string>();
    const Image raw = read_image(d / "raw.png");
    const Image psi = read_image(d / "psi.exr");
    torch::Tensor valid = torch::ones({1, 1, raw.height, raw.width});
    if (fs::exists(d / "valid.png")) valid = (image_tensor(read_image(d / "valid.png")) > 0.5).to(torch::kFloat32);
    torch::Tensor p = image_tensor(psi);
    valid = valid * torch::isfinite(p).to(torch::kFloat32);
    s.raw.push_back(image_tensor(raw));
    s.psi.push_back(torch::nan_to_num(p, 0.0, 0.0, 0.0));
    s.valid.push_back(valid);
    s.ids.push_back(it.at("id").get<std::string>());
  }
  if (s.raw.empty()) throw UsageError(dir.string() + ": no items in the " + split + " split");
  return s;
}

namespace {
struct Crop {
  torch::Tensor raw, psi, valid;
};
// Random crops at even offsets (the CFA phase), crop_px or the whole (16-multiple) frame if smaller.
std::vector<Crop> epoch_crops(const ImageSet& set, const FcnOptions& o, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<Crop> crops;
  for (std::size_t i = 0; i < set.raw.size(); ++i) {
    const std::int64_t H = set.raw[i].size(2), W = set.raw[i].size(3);
    const std::int64_t ch = std::min<std::int64_t>(o.crop_px, H / kStride * kStride), cw = std::min<std::int64_t>(o.crop_px, W / kStride * kStride);
    if (ch < kStride || cw < kStride) continue;
    for (int k = 0; k < o.crops_per_item; ++k) {
      const std::int64_t y = 2 * std::int64_t(rng.below(std::uint64_t((H - ch) / 2 + 1)));
      const std::int64_t x = 2 * std::int64_t(rng.below(std::uint64_t((W - cw) / 2 + 1)));
      auto cut = [&](const torch::Tensor& t) { return t.slice(2, y, y + ch).slice(3, x, x + cw); };
      crops.push_back({cut(set.raw[i]), cut(set.psi[i]), cut(set.valid[i])});
    }
  }
  return crops;
}

// Batches of same-size crops (crops from frames smaller than crop_px go alone).
template <class Fn>
void for_batches(const std::vector<Crop>& crops, const std::vector<std::int64_t>& order, int batch, Fn fn) {
  std::vector<std::int64_t> cur;
  auto flush = [&] {
    if (cur.empty()) return;
    std::vector<torch::Tensor> r, p, v;
    for (auto i : cur) r.push_back(crops[i].raw), p.push_back(crops[i].psi), v.push_back(crops[i].valid);
    fn(torch::cat(r), torch::cat(p), torch::cat(v));
    cur.clear();
  };
  for (auto i : order) {
    if (!cur.empty() && (crops[i].raw.sizes() != crops[cur[0]].raw.sizes())) flush();
    cur.push_back(i);
    if (int(cur.size()) == batch) flush();
  }
  flush();
}
}  // namespace

namespace {
// The epoch loop both whole-image stages share: resume, random crops, our own shuffle, the progress
// bar, a checkpoint per epoch. `loss_of` returns the batch loss, or an undefined tensor to skip it;
// `lr_of` the learning-rate factor of an epoch (1 keeps the optimiser's rates).
template <class Loss>
FcnReport crop_epochs(DepthNet& net, torch::optim::Optimizer& optim, const ImageSet& train, const FcnOptions& crops_opt, int epochs,
                      std::size_t max_steps, std::uint64_t seed, std::uint64_t seed_offset, std::string key,
                      const fs::path& checkpoint, bool progress, const std::string& label, const std::function<double(int)>& lr_of,
                      Loss loss_of) {
  const auto t0 = std::chrono::steady_clock::now();
  FcnReport rep;
  int start = 0;
  std::string data;
  // The checkpoint's key also holds what the stage starts from (the weights and batch-norm statistics
  // the earlier stages left) and how it cuts its crops: after a retrained earlier stage, or with
  // another crop size, a finished checkpoint of this stage is not resumed (it would bring back the old
  // weights of every layer).
  {
    std::vector<torch::Tensor> state = net->parameters();
    for (const auto& b : net->buffers()) state.push_back(b);
    key = key_of({{"stage", key}, {"start", data_digest(state)}, {"crop_px", crops_opt.crop_px},
                  {"crops_per_item", crops_opt.crops_per_item}, {"batch", crops_opt.batch}});
  }
  if (!checkpoint.empty()) {
    std::vector<torch::Tensor> all = train.raw;
    all.insert(all.end(), train.psi.begin(), train.psi.end());
    data = data_digest(all);
  }
  if (json st = load_checkpoint(checkpoint, key, data, *net, optim); !st.is_null()) {
    start = st.at("epoch").get<int>();
    rep.train_loss = st.at("train_loss").get<std::vector<double>>();
    rep.steps = st.at("steps").get<std::size_t>();
    rep.seconds = st.value("seconds", 0.0);  // time spent before the resume
  }
  std::vector<double> base_lr;
  for (auto& g : optim.param_groups()) base_lr.push_back(g.options().get_lr());
  for (int epoch = start; epoch < epochs; ++epoch) {
    if (max_steps && rep.steps >= max_steps) break;
    for (std::size_t g = 0; g < base_lr.size(); ++g) optim.param_groups()[g].options().set_lr(base_lr[g] * lr_of(epoch));
    const std::vector<Crop> crops = epoch_crops(train, crops_opt, derive_seed(seed, seed_offset + std::uint64_t(epoch)));
    const std::vector<std::int64_t> order = shuffled(crops.size(), derive_seed(seed, seed_offset + 100 + std::uint64_t(epoch)));
    std::unique_ptr<Progress> bar;
    if (progress) bar = std::make_unique<Progress>(label + " epoch " + std::to_string(epoch + 1) + "/" + std::to_string(epochs), crops.size());
    double sum = 0;
    std::size_t seen = 0;
    for_batches(crops, order, crops_opt.batch, [&](const torch::Tensor& raw, const torch::Tensor& psi, const torch::Tensor& valid) {
      if (max_steps && rep.steps >= max_steps) return;
      optim.zero_grad();
      const torch::Tensor loss = loss_of(raw, psi, valid);
      if (!loss.defined()) return;
      loss.backward();
      optim.step();
      sum += loss.item<double>() * double(raw.size(0));
      seen += std::size_t(raw.size(0));
      ++rep.steps;
      if (bar) bar->tick(std::size_t(raw.size(0)));
    });
    if (bar) bar->finish();
    rep.train_loss.push_back(seen ? sum / double(seen) : 0.0);
    spdlog::info("{} epoch {}/{}: loss {:.4f}", label, epoch + 1, epochs, rep.train_loss.back());
    if (!checkpoint.empty())
      save_checkpoint(checkpoint, *net, optim,
                      {{"key", key}, {"data", data}, {"epoch", epoch + 1}, {"train_loss", rep.train_loss}, {"steps", rep.steps},
                       {"seconds", rep.seconds + seconds_since(t0)}});
  }
  rep.seconds += seconds_since(t0);
  return rep;
}
}  // namespace

torch::Tensor two_hot_loss(const torch::Tensor& logp, const torch::Tensor& psi, const torch::Tensor& valid, const std::vector<double>& cp,
                           const torch::Tensor& class_weight) {
  const std::int64_t C = std::int64_t(cp.size());
  const double lo = cp.front(), step = (cp.back() - cp.front()) / double(C - 1);
  const torch::Tensor ok = (valid > 0.5).logical_and(torch::isfinite(psi));
  // Fractional class position t in [0, C-1]; left-out pixels sit at 0 and get weight 0.
  const torch::Tensor t = torch::where(ok, (psi - lo) / step, torch::zeros_like(psi)).clamp(0, double(C - 1));
  const torch::Tensor k = t.floor().clamp_max(double(C - 2)).to(torch::kInt64);
  const torch::Tensor f = (t - k.to(t.scalar_type())).to(logp.scalar_type());
  torch::Tensor q = torch::zeros_like(logp);
  q.scatter_add_(1, k, 1 - f);
  q.scatter_add_(1, k + 1, f);
  const torch::Tensor w = class_weight.to(logp.scalar_type()).index({t.round().to(torch::kInt64)}) * ok.to(logp.scalar_type());  // [B,1,H,W]
  const torch::Tensor per_pixel = -(q * logp).sum(1, true);
  return (w * per_pixel).sum() / w.sum().clamp_min(1e-12);
}

namespace {
// Class weights 1 / sqrt(frequency) of the training frames' pixels (normalised to mean 1): rendered
// scenes put a quarter of their pixels at the far end of the range, which would otherwise dominate.
torch::Tensor balanced_class_weights(const ImageSet& train, const std::vector<double>& cp) {
  torch::Tensor count = torch::zeros({std::int64_t(cp.size())}, torch::kFloat64);
  for (std::size_t i = 0; i < train.raw.size(); ++i) {
    const torch::Tensor t = class_targets(train.psi[i], train.valid[i], cp).flatten();
    const torch::Tensor ok = t.masked_select(t >= 0);
    count += torch::bincount(ok, {}, std::int64_t(cp.size())).to(torch::kFloat64);
  }
  const torch::Tensor w = 1.0 / (count + 1).sqrt();
  return (w / w.mean()).to(torch::kFloat32);
}
}  // namespace

FcnReport train_fcn_discrete(DepthNet& net, const ImageSet& train, const FcnOptions& opt, std::uint64_t seed, const fs::path& checkpoint,
                             bool progress) {
  torch::optim::Adam optim(net->pretrained_parameters(), torch::optim::AdamOptions(opt.learning_rate));
  const std::string key = key_of({{"stage", "fcn"}, {"seed", seed}, {"epochs", opt.epochs}, {"lr", opt.learning_rate}, {"n", train.raw.size()},
                                  {"balance", opt.balance_classes}, {"decay", opt.decay}, {"head", "softmax-then-bilinear"},
                                  {"targets", opt.targets}});
  const auto& cp = net->spec().class_psi;
  const torch::Tensor class_weight = opt.balance_classes ? balanced_class_weights(train, cp) : torch::ones({std::int64_t(cp.size())});
  net->train();
  return crop_epochs(net, optim, train, opt, opt.epochs, opt.max_steps, seed, 400, key, checkpoint, progress, "FCN (discrete)",
                     [&](int epoch) { return std::pow(opt.decay, epoch); },
                     [&](const torch::Tensor& raw, const torch::Tensor& psi, const torch::Tensor& valid) {
                       if ((valid > 0.5).sum().item<std::int64_t>() == 0) return torch::Tensor();
                       // Cross entropy of the interpolated probabilities (what inference reads).
                       const torch::Tensor logp = torch::log(net->dense_probs(raw).clamp_min(1e-8));
                       if (opt.targets == "two-hot") return two_hot_loss(logp, psi, valid, cp, class_weight);
                       return torch::nn::functional::nll_loss(logp, class_targets(psi, valid, cp).squeeze(1),
                                                              torch::nn::functional::NLLLossFuncOptions().ignore_index(-100).weight(class_weight));
                     });
}

double fit_regression_head(DepthNet& net, const ImageSet& train, std::uint64_t seed) {
  torch::NoGradGuard ng;
  net->eval();
  const int C = net->spec().classes();
  // Up to 4000 valid pixels per frame, least squares psi ~ w . p + b on the class probabilities p
  // (they sum to one, so w and b are not unique: a small ridge picks the least-norm solution).
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(C + 1, C + 1);
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(C + 1);
  std::vector<std::pair<Eigen::VectorXd, double>> samples;
  Rng rng(seed);
  for (std::size_t i = 0; i < train.raw.size(); ++i) {
    const std::int64_t H = train.raw[i].size(2) / kStride * kStride, W = train.raw[i].size(3) / kStride * kStride;
    if (H < kStride || W < kStride) continue;
    const torch::Tensor logits = net->dense_probs(train.raw[i].slice(2, 0, H).slice(3, 0, W)).to(torch::kFloat64).contiguous();
    const torch::Tensor psi = train.psi[i].slice(2, 0, H).slice(3, 0, W).to(torch::kFloat64).contiguous();
    const torch::Tensor val = train.valid[i].slice(2, 0, H).slice(3, 0, W).contiguous();
    auto la = logits.accessor<double, 4>();
    auto pa = psi.accessor<double, 4>();
    auto va = val.accessor<float, 4>();
    for (int k = 0; k < 4000; ++k) {
      const std::int64_t y = std::int64_t(rng.below(std::uint64_t(H))), x = std::int64_t(rng.below(std::uint64_t(W)));
      if (va[0][0][y][x] < 0.5) continue;
      Eigen::VectorXd f(C + 1);
      for (int c = 0; c < C; ++c) f[c] = la[0][c][y][x];
      f[C] = 1;
      A += f * f.transpose();
      rhs += f * pa[0][0][y][x];
      samples.push_back({f, pa[0][0][y][x]});
    }
  }
  if (samples.empty()) throw UsageError("FCN regression: no valid pixels to fit the head");
  A.diagonal().array() += 1e-4 * A.diagonal().mean();
  const Eigen::VectorXd w = A.ldlt().solve(rhs);
  double mad = 0;
  for (auto& [f, p] : samples) mad += std::fabs(f.dot(w) - p);
  mad /= double(samples.size());
  auto wt = torch::zeros({1, C, 1, 1});
  for (int c = 0; c < C; ++c) wt[0][c][0][0] = w[c];
  net->regress->weight.copy_(wt);
  net->regress->bias.fill_(w[C]);
  net->train();
  return mad;
}

FcnReport train_fcn_continuous(DepthNet& net, const ImageSet& train, const ContinuousOptions& opt, const FcnOptions& crops_opt,
                               std::uint64_t seed, const fs::path& checkpoint, bool progress) {
  std::vector<torch::optim::OptimizerParamGroup> groups;
  groups.emplace_back(net->regress->parameters(), std::make_unique<torch::optim::AdamOptions>(opt.learning_rate));
  groups.emplace_back(net->pretrained_parameters(), std::make_unique<torch::optim::AdamOptions>(opt.learning_rate * opt.pretrained_factor));
  torch::optim::Adam optim(groups, torch::optim::AdamOptions(opt.learning_rate));
  json key_fields = {{"stage", "continuous"}, {"seed", seed}, {"epochs", opt.epochs}, {"lr", opt.learning_rate}, {"loss", opt.loss},
                     {"pretrained_factor", opt.pretrained_factor}, {"head", "softmax-then-bilinear"}};
  // Only when used, so that the checkpoints written before the option existed keep their keys.
  if (opt.class_loss_weight > 0) key_fields["class_loss_weight"] = opt.class_loss_weight;
  const std::string key = key_of(key_fields);
  const auto& cp = net->spec().class_psi;
  const torch::Tensor class_weight = opt.class_loss_weight > 0 ? balanced_class_weights(train, cp) : torch::Tensor();
  // Batch norm keeps the statistics of the pre-trained stages (eval mode; gradients still flow):
  // the least-squares head was fitted on them, and small crop batches would only add noise.
  net->eval();
  return crop_epochs(net, optim, train, crops_opt, opt.epochs, opt.max_steps, seed, 600, key, checkpoint, progress,
                     "FCN (continuous, " + opt.loss + ")", [](int) { return 1.0; },
                     [&](const torch::Tensor& raw, const torch::Tensor& psi, const torch::Tensor& valid) {
                       const double count = valid.sum().item<double>();
                       if (count < 1) return torch::Tensor();
                       if (opt.class_loss_weight <= 0) {
                         const torch::Tensor d = (net->dense_psi(raw) - psi) * valid;
                         return (opt.loss == "l1" ? d.abs() : d.square()).sum() / count;
                       }
                       // dense_psi and dense_probs share the stride-16 probabilities.
                       const torch::Tensor low = net->low_probs(raw);
                       const torch::Tensor d = (upsample16(net->regress(low), raw.size(2), raw.size(3)) - psi) * valid;
                       const torch::Tensor logp = torch::log(upsample16(low, raw.size(2), raw.size(3)).clamp_min(1e-8));
                       const torch::Tensor ce = torch::nn::functional::nll_loss(
                           logp, class_targets(psi, valid, cp).squeeze(1),
                           torch::nn::functional::NLLLossFuncOptions().ignore_index(-100).weight(class_weight));
                       return (opt.loss == "l1" ? d.abs() : d.square()).sum() / count + opt.class_loss_weight * ce;
                     });
}

}  // namespace phasebench::fcn
