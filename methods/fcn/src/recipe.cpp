// train_fcn: the whole recipe of train.h, stage after stage, resuming from work/.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

#include "phasebench/core/atomic_file.h"
#include "phasebench/core/error.h"
#include "phasebench/core/json_fields.h"
#include "phasebench/core/rng.h"
#include "phasebench/core/sha256.h"
#include "phasebench/methods/fcn/evaluate.h"
#include "phasebench/methods/fcn/train.h"
#include "phasebench/reports/plot.h"
#include "phasebench/simulate/dataset.h"

namespace phasebench::fcn {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {
json confusion_summary(const metrics::ConfusionMatrix& cm) { return {{"top1", cm.top1()}, {"within1", cm.within(1)}, {"count", cm.total()}}; }

void plot_losses(const fs::path& out, const std::string& title, const std::vector<std::pair<std::string, std::vector<double>>>& curves) {
  if (!reports::gnuplot_available()) return;
  reports::LinePlot p;
  p.title = title;
  p.xlabel = "epoch";
  p.ylabel = "training loss";
  for (const auto& [name, v] : curves) {
    reports::Series s{name, {}, {}, "linespoints"};
    for (std::size_t i = 0; i < v.size(); ++i) s.x.push_back(double(i + 1)), s.y.push_back(v[i]);
    if (!v.empty()) p.series.push_back(s);
  }
  if (!p.series.empty()) reports::write_plot(p, out, false);
}

void plot_mask(const fs::path& out, OpticsLayer& initial, OpticsLayer& learned) {
  if (!reports::gnuplot_available()) return;
  torch::NoGradGuard ng;
  const torch::Tensor rho = torch::linspace(0, 1, 501, torch::kFloat64);
  reports::LinePlot p;
  p.title = "Ring mask phase at 450 nm: start and learned";
  p.xlabel = "normalised pupil radius rho";
  p.ylabel = "phase (rad)";
  for (auto [name, layer] : {std::pair{"start", &initial}, std::pair{"learned", &learned}}) {
    const torch::Tensor ph = (*layer)->mask_profile(rho).contiguous();
    reports::Series s{name, {}, {}, "lines"};
    for (std::int64_t i = 0; i < rho.size(0); ++i) s.x.push_back(rho[i].item<double>()), s.y.push_back(ph[i].item<double>());
    p.series.push_back(s);
  }
  reports::write_plot(p, out, false);
}
}  // namespace

ImagesSetLocation images_set_location(const fs::path& images_spec, const simulate::CameraConfig& camera, const fs::path& images_root) {
  // Named by content only: the camera's JSON and the images spec's (not the model's name), so two
  // models with the same camera and images spec find the same folder.
  const std::string cam_text = camera.to_json().dump(1) + "\n";
  const std::string cam_digest = sha256_hex(cam_text).substr(0, 12);
  ImagesSetLocation loc;
  loc.camera_file = fs::absolute(images_root / ("camera-" + cam_digest + ".json"));
  loc.spec = load_json_file(images_spec.string());
  loc.spec["camera"] = loc.camera_file.string();
  loc.spec["name"] = loc.spec.value("name", std::string("images")) + "-camera-" + cam_digest;
  const std::string key = loc.spec.dump() + "|" + cam_text;
  loc.dir = images_root / ("images-" + sha256_hex(key).substr(0, 12));
  return loc;
}

std::vector<double> class_prior_of_set(const fs::path& images_dir, const std::string& split, const std::vector<double>& class_psi) {
  if (class_psi.size() < 2) throw UsageError("class prior: needs at least two classes");
  const json manifest = load_json_file((images_dir / "manifest.json").string());
  if (!manifest.contains("splits") || !manifest["splits"].contains(split))
    throw UsageError("class prior: " + images_dir.string() + " has no split " + split);
  const double lo = class_psi.front(), step = class_psi[1] - class_psi[0];
  std::vector<double> counts(class_psi.size(), 0.0);
  for (const auto& id : manifest["splits"][split]) {
    const json meta = load_json_file((images_dir / "items" / id.get<std::string>() / "meta.json").string());
    for (const auto& b : meta.at("psi").at("histogram")) {
      // The training targets' rule: round((psi - lo) / step), clamped to the classes (ties to even, as torch).
      const double k = std::clamp(std::nearbyint((b.at("psi").get<double>() - lo) / step), 0.0, double(class_psi.size() - 1));
      counts[std::size_t(k)] += b.at("pixels").get<double>();
    }
  }
  const double total = std::accumulate(counts.begin(), counts.end(), 0.0);
  if (total <= 0) throw UsageError("class prior: split " + split + " of " + images_dir.string() + " has no pixels");
  for (double& c : counts) c /= total;
  return counts;
}

DepthModel train_fcn(const FcnTrainSpec& spec, const fs::path& out, const fs::path& work, const fs::path& images_root) {
  const auto t0 = std::chrono::steady_clock::now();
  torch::set_num_threads(spec.threads);
  torch::manual_seed(spec.seed);
  fs::create_directories(out);
  fs::create_directories(work);
  const simulate::Cfa cfa = spec.camera.sensor.cfa;
  const double sigma = spec.camera.sensor.noise.awgn_sigma_dn;
  json training = {{"spec", spec.resolved}, {"command", "phasebench train fcn --spec <spec> --out " + out.string()}};

  // The classifier must not see a scene the FCN is validated on: checked before any training.
  const simulate::DatasetSpec patches_spec = simulate::load_dataset_spec(spec.patches.spec);
  if (spec.stages_fcn)
    simulate::refuse_train_test_overlap(patches_spec, simulate::load_dataset_spec(spec.images_spec), "FCN " + spec.name + " patches");
  // Stage 1: the classifier with the mask learned (soft edges), then hardened on the learned mask.
  simulate::ensure_dataset(spec.patches);
  const PatchContexts train_ctx = load_contexts(spec.patches.dir, "train", spec.classifier.max_contexts);
  const PatchContexts test_ctx = load_contexts(spec.patches.dir, "test");
  if (train_ctx.contexts.size(-1) < train_ctx.patch_px + spec.optics.kernel_px - 1)
    throw ConfigError("optics.kernel_px: " + std::to_string(spec.optics.kernel_px) + " px needs contexts of at least " +
                      std::to_string(train_ctx.patch_px + spec.optics.kernel_px - 1) + " px; the patches set has " +
                      std::to_string(train_ctx.contexts.size(-1)) + " (raise its context_px)");
  spdlog::info("FCN {}: {} train / {} test contexts of {} px, {} classes, mask {}", spec.name, train_ctx.contexts.size(0),
               test_ctx.contexts.size(0), train_ctx.contexts.size(-1), spec.network.classes(), spec.learn_mask ? "learned" : "fixed");
  DepthNet net(spec.network);
  OpticsLayer optics(spec.camera, spec.optics);
  OpticsLayerOptions hard_opt = spec.optics;
  hard_opt.edge_width = 0;
  hard_opt.learn_phases = hard_opt.learn_radii = false;
  OpticsLayer start_optics(spec.camera, hard_opt);
  const ClassifierReport c1 = train_classifier(net, optics, train_ctx, test_ctx, spec.classifier, cfa, sigma, spec.seed,
                                               spec.classifier.epochs, work / "classifier.pt");
  const simulate::CameraConfig learned_camera = optics->camera();
  OpticsLayer hard(learned_camera, hard_opt);
  ClassifierReport c2;
  if (spec.learn_mask && spec.classifier.harden_epochs > 0) {
    ClassifierOptions h = spec.classifier;
    h.learning_rate *= std::pow(spec.classifier.decay, spec.classifier.epochs);
    h.max_steps = 0;
    c2 = train_classifier(net, hard, train_ctx, test_ctx, h, cfa, sigma, derive_seed(spec.seed, 2), spec.classifier.harden_epochs,
                          work / "classifier-hard.pt");
  }
  const metrics::ConfusionMatrix cm_graph = evaluate_classifier(net, hard, test_ctx, cfa, sigma, derive_seed(spec.seed, 999));
  training["classifier"] = {{"train_loss", c1.train_loss}, {"test_top1", c1.test_top1}, {"mask_history", c1.mask_history},
                            {"harden_train_loss", c2.train_loss}, {"harden_test_top1", c2.test_top1},
                            {"seconds", c1.seconds + c2.seconds}, {"steps", c1.steps + c2.steps},
                            {"test_in_graph", confusion_summary(cm_graph)},
                            {"start_mask", {{"radii", spec.camera.mask.radii}, {"phases_rad", spec.camera.mask.phases_rad}}},
                            {"learned_mask", {{"radii", learned_camera.mask.radii}, {"phases_rad", learned_camera.mask.phases_rad}}}};
  if (!spec.learn_mask && patches_spec.camera.to_json() == spec.camera.to_json()) {
    // The fixed mask is the one the set was imaged with: score on simulate/'s own raw patches too.
    const metrics::ConfusionMatrix cm_raw = evaluate_classifier_on_raws(net, spec.patches.dir, "test");
    training["classifier"]["test_on_dataset_raws"] = confusion_summary(cm_raw);
  }
  spdlog::info("FCN {}: classifier test top-1 {:.3f}, +-1 {:.3f} ({:.0f} s)", spec.name, cm_graph.top1(), cm_graph.within(1),
               c1.seconds + c2.seconds);
  write_text_atomic(out / "camera.json", learned_camera.to_json().dump(1) + "\n");
  plot_losses(out / "classifier_loss.svg", "Psi classifier: training loss (cross entropy)",
              {{"mask " + std::string(spec.learn_mask ? "learned" : "fixed"), c1.train_loss}, {"hardened", c2.train_loss}});
  if (spec.learn_mask) plot_mask(out / "mask.svg", start_optics, hard);

  DepthModel model;
  model.net = net;
  model.camera = learned_camera;
  if (spec.stages_fcn) {
    // Stage 2: the images set from the renders, imaged through the model's camera (its mask learned or fixed).
    const ImagesSetLocation loc = images_set_location(spec.images_spec, learned_camera, images_root.empty() ? work : images_root);
    fs::create_directories(loc.camera_file.parent_path());
    write_text_atomic(loc.camera_file, learned_camera.to_json().dump(1) + "\n");
    const simulate::DatasetSpec images_spec = simulate::parse_dataset_spec(loc.spec);
    const fs::path& images_dir = loc.dir;
    if (!fs::exists(images_dir / "manifest.json")) {
      spdlog::info("building the images set {} through the model's camera ({} mask)", images_dir.string(),
                   spec.learn_mask ? "learned" : "fixed");
      simulate::build_dataset(images_spec, images_dir, true);  // a model training beside it may share the set: wait
    }
    const ImageSet train_set = load_image_set(images_dir, "train");
    model.class_prior = class_prior_of_set(images_dir, "train", net->spec().class_psi);
    spdlog::info("FCN {}: {} training frames", spec.name, train_set.raw.size());
    const FcnReport f1 = train_fcn_discrete(net, train_set, spec.fcn, derive_seed(spec.seed, 3), work / "fcn.pt");
    model.continuous = false;
    const FcnEvaluation e1 = evaluate_fcn(model, images_dir, "test");
    write_evaluation(e1, learned_camera, out / "validation-discrete", "FCN (discrete)");
    spdlog::info("FCN {} discrete: top-1 {:.3f}, +-1 {:.3f}, MAD {:.3f}, MAPE {:.2f} %", spec.name, e1.confusion.top1(),
                 e1.confusion.within(1), e1.mad_discrete, e1.mape_discrete);
    // Stage 3: regression head by least squares, then end to end.
    const double fit_mad = fit_regression_head(net, train_set, derive_seed(spec.seed, 4));
    const FcnReport f2 = train_fcn_continuous(net, train_set, spec.continuous, spec.fcn, derive_seed(spec.seed, 5), work / "continuous.pt");
    model.continuous = true;  // the head is fitted by least squares even with no fine-tuning epochs
    const FcnEvaluation e2 = evaluate_fcn(model, images_dir, "test");
    write_evaluation(e2, learned_camera, out / "validation", "FCN (continuous)");
    spdlog::info("FCN {} continuous: MAD {:.3f} (discrete {:.3f}), MAPE {:.2f} %, textureless MAD {:.3f}", spec.name, e2.mad_continuous,
                 e2.mad_discrete, e2.mape_continuous, e2.mad_textureless);
    training["fcn"] = {{"train_loss", f1.train_loss}, {"seconds", f1.seconds}, {"steps", f1.steps},
                       {"validation", e1.to_json()}, {"train_frames", train_set.raw.size()},
                       {"images_set", {{"dir", images_dir.string()}, {"manifest_sha256", sha256_file(images_dir / "manifest.json")}}}};
    training["continuous"] = {{"least_squares_mad", fit_mad}, {"train_loss", f2.train_loss}, {"seconds", f2.seconds},
                              {"steps", f2.steps}, {"validation", e2.to_json()}};
    plot_losses(out / "fcn_loss.svg", "FCN: training loss per epoch", {{"discrete (cross entropy)", f1.train_loss}, {"continuous (" + spec.continuous.loss + ")", f2.train_loss}});
  }
  training["patches_set"] = {{"dir", spec.patches.dir.string()}, {"manifest_sha256", sha256_file(spec.patches.dir / "manifest.json")}};
  // Training time over all runs of this spec (resumes included), and this invocation's wall time.
  double stage_seconds = training["classifier"]["seconds"].get<double>();
  for (const char* k : {"fcn", "continuous"})
    if (training.contains(k)) stage_seconds += training[k]["seconds"].get<double>();
  training["training_seconds"] = stage_seconds;
  training["seconds_this_run"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  training["threads"] = torch::get_num_threads();
  model.provenance = training;
  save_model(model, out);
  write_text_atomic(out / "training.json", training.dump(1) + "\n");
  return model;
}

}  // namespace phasebench::fcn
