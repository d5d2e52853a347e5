// LISTA training in LibTorch. The only translation unit of the project that includes torch: the
// network's inference (network.cpp) is plain Eigen, so the harness and the CLI's restore do not
// pay for autograd.
#include "phasebench/methods/lista/train.h"

#include <spdlog/spdlog.h>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

#include "phasebench/core/atomic_file.h"
#include "phasebench/core/error.h"
#include "phasebench/core/image_io.h"
#include "phasebench/core/json_fields.h"
#include "phasebench/core/paths.h"
#include "phasebench/core/progress.h"
#include "phasebench/core/rng.h"
#include "phasebench/core/sha256.h"
#include "phasebench/methods/lista/restore.h"
#include "phasebench/methods/sparse/dictionary.h"
#include "phasebench/methods/sparse/patches.h"
#include "phasebench/reports/plot.h"
#include "phasebench/simulate/dataset.h"

namespace phasebench::lista {
namespace fs = std::filesystem;
using nlohmann::json;

// ---------------------------------------------------------------- pairs

TrainingPairs pairs_from_capture(const Image& raw, const Image& aif, simulate::Cfa cfa, const PairOptions& opt) {
  if (raw.channels != 1 || aif.channels != 3 || raw.width != aif.width || raw.height != aif.height)
    throw UsageError("LISTA pairs: need a one-channel raw and an RGB all-in-focus image of the same size");
  if (opt.stride < 2 || opt.stride % 2) throw UsageError("pairs.stride: must be even");
  const int p = opt.patch;
  if (raw.width < p || raw.height < p) return {};
  sparse::Origins o;
  for (int y = 0; y + p <= raw.height; y += opt.stride)
    for (int x = 0; x + p <= raw.width; x += opt.stride) o.push_back({x, y});
  if (opt.max_per_item > 0 && o.size() > std::size_t(opt.max_per_item)) {
    Rng rng(opt.seed);
    for (std::size_t i = 0; i < std::size_t(opt.max_per_item); ++i) std::swap(o[i], o[i + rng.below(o.size() - i)]);
    o.resize(std::size_t(opt.max_per_item));
  }
  const RawPatches rp = raw_patches(raw, cfa, o, p);
  Eigen::MatrixXd x = sparse::extract_patches(aif, o, p);  // 3 p^2 x N, channel-major
  const int p2 = p * p;
  for (Eigen::Index j = 0; j < x.cols(); ++j)
    for (int c = 0; c < 3; ++c) x.col(j).segment(c * p2, p2).array() -= double(rp.dc(c, j));
  TrainingPairs t;
  t.y = rp.y;
  if (opt.srgb_weight) {
    // d sRGB / d linear at the patch's DC per colour, squared, normalised to mean 1 over the capture.
    auto slope = [](double l) {
      l = std::max(l, 0.0031308);  // the linear toe: 12.92
      return 1.055 / 2.4 * std::pow(l, 1.0 / 2.4 - 1.0);
    };
    const int rows = opt.output == Output::Rgb ? 3 * p2 : 2 * p2;
    t.weight.resize(rows, x.cols());
    for (Eigen::Index j = 0; j < x.cols(); ++j) {
      double w[3];
      for (int c = 0; c < 3; ++c) w[c] = std::pow(slope(double(rp.dc(c, j))), 2);
      if (opt.output == Output::Rgb) {
        for (int c = 0; c < 3; ++c) t.weight.col(j).segment(c * p2, p2).setConstant(float(w[c]));
      } else {  // luma and chroma mix the colours: their mean weight
        t.weight.col(j).setConstant(float((w[0] + w[1] + w[2]) / 3));
      }
    }
    if (t.weight.size()) t.weight /= t.weight.mean();
  }
  if (opt.output == Output::Rgb)
    t.target = x.cast<float>();
  else
    t.target = (rgb_to_ycbcr422(p) * x).cast<float>();
  if (opt.transpose) append_pairs(t, transposed_pairs(t, p));
  return t;
}

TrainingPairs transposed_pairs(const TrainingPairs& t, int p) {
  const Eigen::Index n = Eigen::Index(t.size()), p2 = p * p;
  if (t.y.rows() != p2 || t.target.rows() != 3 * p2) throw UsageError("pairs.transpose: needs RGB pairs of p x p patches");
  TrainingPairs o;
  o.y.resize(t.y.rows(), n);
  o.target.resize(t.target.rows(), n);
  if (t.weight.size()) o.weight.resize(t.weight.rows(), n);
  for (int y = 0; y < p; ++y)
    for (int x = 0; x < p; ++x) {
      o.y.row(x * p + y) = t.y.row(y * p + x);
      for (int c = 0; c < 3; ++c) {
        o.target.row(c * p2 + x * p + y) = t.target.row(c * p2 + y * p + x);
        if (t.weight.size()) o.weight.row(c * p2 + x * p + y) = t.weight.row(c * p2 + y * p + x);
      }
    }
  return o;
}

void append_pairs(TrainingPairs& into, const TrainingPairs& more) {
  if (more.size() == 0) return;
  if (into.size() == 0) {
    into = more;
    return;
  }
  const Eigen::Index n = into.y.cols();
  into.y.conservativeResize(Eigen::NoChange, n + more.y.cols());
  into.y.rightCols(more.y.cols()) = more.y;
  into.target.conservativeResize(Eigen::NoChange, n + more.target.cols());
  into.target.rightCols(more.target.cols()) = more.target;
  if (into.weight.size() || more.weight.size()) {
    if (into.weight.cols() != n || more.weight.cols() != more.y.cols())
      throw Error("LISTA pairs: cannot append weighted and unweighted pairs");
    into.weight.conservativeResize(Eigen::NoChange, n + more.weight.cols());
    into.weight.rightCols(more.weight.cols()) = more.weight;
  }
}

TrainingPairs pairs_from_dataset(const fs::path& dir, const std::string& split, simulate::Cfa cfa, const PairOptions& opt) {
  const fs::path mf = dir / "manifest.json";
  if (!fs::exists(mf)) throw UsageError("dataset " + dir.string() + ": not built (no manifest.json)");
  const json m = load_json_file(mf.string());
  simulate::refuse_evaluation_only_sources(m, "LISTA training set " + dir.string());
  std::vector<std::string> ids;
  for (const std::string s : {"train", "test"})
    if ((split == "all" || split == s) && m.contains("splits") && m["splits"].contains(s))
      for (const auto& i : m["splits"][s]) ids.push_back(i.get<std::string>());
  std::sort(ids.begin(), ids.end());
  TrainingPairs all;
  std::uint64_t k = 0;
  for (const auto& id : ids) {
    const fs::path item = dir / "items" / id;
    if (!fs::exists(item / "raw.png") || !fs::exists(item / "aif.exr")) continue;
    PairOptions o = opt;
    o.seed = derive_seed(opt.seed, k++);
    append_pairs(all, pairs_from_capture(read_image(item / "raw.png"), read_image(item / "aif.exr"), cfa, o));
  }
  if (all.size() == 0) throw UsageError("dataset " + dir.string() + ": no raw.png + aif.exr items in split " + split);
  return all;
}

double mean_loss(const Network& net, const TrainingPairs& pairs) {
  if (pairs.size() == 0) return 0;
  double s = 0;
  const Eigen::Index chunk = 16384;
  for (Eigen::Index b = 0; b < pairs.y.cols(); b += chunk) {
    const Eigen::Index n = std::min(chunk, pairs.y.cols() - b);
    const Eigen::MatrixXf e = lista_forward(net, pairs.y.middleCols(b, n)) - pairs.target.middleCols(b, n);
    s += pairs.weight.size() ? double((e.array().square() * pairs.weight.middleCols(b, n).array()).sum()) : double(e.squaredNorm());
  }
  return s / double(pairs.target.size());
}

// ---------------------------------------------------------------- torch model

namespace {
torch::Tensor to_tensor(const Eigen::MatrixXf& m) {  // rows x cols, row-major copy
  torch::Tensor t = torch::empty({m.rows(), m.cols()}, torch::kFloat32);
  auto a = t.accessor<float, 2>();
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) a[i][j] = m(i, j);
  return t;
}
Eigen::MatrixXf to_eigen(const torch::Tensor& t0) {
  const torch::Tensor t = t0.detach().contiguous();
  Eigen::MatrixXf m(t.size(0), t.size(1));
  auto a = t.accessor<float, 2>();
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) m(i, j) = a[i][j];
  return m;
}
// Column-major p x N Eigen data seen as N x p rows (one patch per row), copied.
torch::Tensor columns_as_rows(const Eigen::MatrixXf& m) {
  return torch::from_blob(const_cast<float*>(m.data()), {m.cols(), m.rows()}, torch::kFloat32).clone();
}

struct ListaModule : torch::nn::Module {
  torch::Tensor w, decoder;
  std::vector<torch::Tensor> s, theta;
  explicit ListaModule(const Network& n) {
    w = register_parameter("w", to_tensor(n.w));
    for (std::size_t l = 0; l < n.s.size(); ++l) s.push_back(register_parameter("s" + std::to_string(l), to_tensor(n.s[l])));
    for (std::size_t l = 0; l < n.theta.size(); ++l)
      theta.push_back(register_parameter("theta" + std::to_string(l), to_tensor(Eigen::MatrixXf(n.theta[l].transpose()))));
    decoder = register_parameter("decoder", to_tensor(n.decoder));
  }
  static torch::Tensor shrink(const torch::Tensor& x, const torch::Tensor& t) {
    return torch::sign(x) * torch::relu(torch::abs(x) - t);
  }
  torch::Tensor codes(const torch::Tensor& y) {  // y: B x p^2 -> B x K
    const torch::Tensor b = torch::matmul(y, w.t());
    torch::Tensor z = shrink(b, theta[0]);
    for (std::size_t l = 0; l < s.size(); ++l) z = shrink(b + torch::matmul(z, s[l].t()), theta[l + 1]);
    return z;
  }
  torch::Tensor forward(const torch::Tensor& y) { return torch::matmul(codes(y), decoder.t()); }  // B x R
  Network to_network(const Network& like) const {
    Network n = like;
    n.w = to_eigen(w);
    for (std::size_t l = 0; l < s.size(); ++l) n.s[l] = to_eigen(s[l]);
    for (std::size_t l = 0; l < theta.size(); ++l) n.theta[l] = to_eigen(theta[l]).row(0).transpose();
    n.decoder = to_eigen(decoder);
    return n;
  }
};

Eigen::MatrixXf rows_as_columns(const torch::Tensor& t) {  // N x R tensor -> R x N matrix
  return to_eigen(t).transpose();
}

json losses_json(const TrainReport& r) { return {{"train_loss", r.train_loss}, {"val_loss", r.val_loss}, {"steps", r.steps}}; }
}  // namespace

Eigen::MatrixXf torch_codes(const Network& net, const Eigen::MatrixXf& y) {
  torch::NoGradGuard ng;
  ListaModule m(net);
  return rows_as_columns(m.codes(columns_as_rows(y)));
}
Eigen::MatrixXf torch_forward(const Network& net, const Eigen::MatrixXf& y) {
  torch::NoGradGuard ng;
  ListaModule m(net);
  return rows_as_columns(m.forward(columns_as_rows(y)));
}

Network train_network(const Network& init, const TrainingPairs& train, const TrainingPairs& val, const TrainOptions& opt,
                      TrainReport* report) {
  init.check();
  if (train.size() == 0) throw UsageError("LISTA training: no training pairs");
  if (train.y.rows() != init.inputs() || train.target.rows() != init.outputs())
    throw UsageError("LISTA training: pair sizes do not match the network");
  if (opt.batch < 1 || opt.epochs < 1 || !(opt.learning_rate > 0)) throw UsageError("LISTA training: bad batch, epochs or learning rate");
  const auto t0 = std::chrono::steady_clock::now();
  // One LibTorch thread: the result then depends on the seed alone, not on the machine's core count
  // (GEMM reduction order). LibTorch chose one thread on our 2-core VM by default anyway.
  torch::set_num_threads(1);
  torch::manual_seed(opt.seed);
  auto model = std::make_shared<ListaModule>(init);
  std::unique_ptr<torch::optim::Optimizer> optim;
  if (opt.optimizer == "adam")
    optim = std::make_unique<torch::optim::Adam>(model->parameters(), torch::optim::AdamOptions(opt.learning_rate));
  else if (opt.optimizer == "sgd")
    optim = std::make_unique<torch::optim::SGD>(model->parameters(), torch::optim::SGDOptions(opt.learning_rate).momentum(0.9));
  else
    throw UsageError("train.optimizer: expected adam or sgd, got \"" + opt.optimizer + "\"");
  auto set_lr = [&](double lr) {
    for (auto& g : optim->param_groups()) g.options().set_lr(lr);
  };
  TrainReport rep;
  int start_epoch = 0;
  const fs::path ckpt_json = opt.checkpoint.empty() ? fs::path() : fs::path(opt.checkpoint.string() + ".json");
  if (!opt.checkpoint.empty() && fs::exists(ckpt_json) && fs::exists(opt.checkpoint)) {
    const json c = load_json_file(ckpt_json.string());
    if (c.value("key", std::string()) == opt.checkpoint_key) {
      torch::serialize::InputArchive in;
      in.load_from(opt.checkpoint.string());
      model->load(in);
      torch::serialize::InputArchive oin;
      in.read("optimizer", oin);
      optim->load(oin);
      start_epoch = c.at("epoch").get<int>();
      rep.train_loss = c.at("train_loss").get<std::vector<double>>();
      rep.val_loss = c.at("val_loss").get<std::vector<double>>();
      rep.steps = c.at("steps").get<std::size_t>();
      rep.resumed_from_epoch = start_epoch;
      spdlog::info("LISTA training: resuming after epoch {} from {}", start_epoch, opt.checkpoint.string());
    } else {
      spdlog::warn("LISTA training: checkpoint {} belongs to another spec; starting afresh", opt.checkpoint.string());
    }
  }
  if (rep.val_loss.empty()) rep.val_loss.push_back(mean_loss(init, val.size() ? val : train));
  const torch::Tensor ty = columns_as_rows(train.y), tt = columns_as_rows(train.target);
  const bool weighted = train.weight.size() > 0;
  const torch::Tensor tw = weighted ? columns_as_rows(train.weight) : torch::Tensor();
  const std::size_t n = train.size();
  const std::size_t batches = (n + std::size_t(opt.batch) - 1) / std::size_t(opt.batch);
  for (int epoch = start_epoch; epoch < opt.epochs; ++epoch) {
    if (opt.max_steps && rep.steps >= opt.max_steps) break;
    set_lr(opt.learning_rate * std::pow(opt.decay, epoch));
    // Our own shuffle: the order depends on the seed and the epoch only.
    std::vector<std::int64_t> order(n);
    std::iota(order.begin(), order.end(), 0);
    Rng rng(derive_seed(opt.seed, std::uint64_t(epoch)));
    for (std::size_t i = n; i > 1; --i) std::swap(order[i - 1], order[rng.below(i)]);
    const torch::Tensor perm = torch::from_blob(order.data(), {std::int64_t(n)}, torch::kInt64).clone();
    double sum = 0;
    std::size_t seen = 0;
    std::unique_ptr<Progress> bar;
    if (opt.progress) bar = std::make_unique<Progress>("LISTA epoch " + std::to_string(epoch + 1) + "/" + std::to_string(opt.epochs), batches);
    for (std::size_t b = 0; b < batches; ++b) {
      if (opt.max_steps && rep.steps >= opt.max_steps) break;
      const std::int64_t lo = std::int64_t(b) * opt.batch, hi = std::min<std::int64_t>(std::int64_t(n), lo + opt.batch);
      const torch::Tensor idx = perm.slice(0, lo, hi);
      const torch::Tensor y = ty.index_select(0, idx), t = tt.index_select(0, idx);
      optim->zero_grad();
      const torch::Tensor loss = weighted ? (tw.index_select(0, idx) * (model->forward(y) - t).square()).mean()
                                          : torch::mse_loss(model->forward(y), t);
      loss.backward();
      if (opt.clip_norm > 0) torch::nn::utils::clip_grad_norm_(model->parameters(), opt.clip_norm);
      optim->step();
      {
        torch::NoGradGuard ng;
        for (auto& th : model->theta) th.clamp_min_(0.0);  // thresholds stay non-negative
      }
      sum += loss.item<double>() * double(hi - lo);
      seen += std::size_t(hi - lo);
      ++rep.steps;
      if (bar) bar->tick();
    }
    if (bar) bar->finish();
    rep.train_loss.push_back(seen ? sum / double(seen) : 0.0);
    const Network now = model->to_network(init);
    rep.val_loss.push_back(mean_loss(now, val.size() ? val : train));
    spdlog::info("LISTA epoch {}/{}: train loss {:.4e}, validation loss {:.4e}", epoch + 1, opt.epochs, rep.train_loss.back(),
                 rep.val_loss.back());
    if (!opt.checkpoint.empty()) {
      fs::create_directories(opt.checkpoint.parent_path());
      torch::serialize::OutputArchive out, oout;
      model->save(out);
      optim->save(oout);
      out.write("optimizer", oout);
      const fs::path tmp = opt.checkpoint.string() + ".tmp";
      out.save_to(tmp.string());
      fs::rename(tmp, opt.checkpoint);
      json c = losses_json(rep);
      c["key"] = opt.checkpoint_key;
      c["epoch"] = epoch + 1;
      write_text_atomic(ckpt_json, c.dump(1) + "\n");
    }
  }
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (report) *report = rep;
  return model->to_network(init);
}

// ---------------------------------------------------------------- spec

ListaTrainSpec parse_lista_train_spec(const json& j) {
  if (!j.is_object()) throw ConfigError("LISTA training spec: expected a JSON object");
  JsonFields f(j, "");
  ListaTrainSpec s;
  s.name = f.string("name");
  if (s.name.empty() || s.name.find('/') != std::string::npos) config_fail("name", "must be a non-empty folder name");
  s.camera = simulate::load_camera(f.string("camera", {}, std::string("thesis-kowa")));
  s.dictionary = f.string("dictionary", {}, sparse::default_dictionary_dir().string());
  s.psis = f.numbers("psis", -20, 30, std::vector<double>{8});
  if (s.psis.empty()) config_fail("psis", "needs at least one Psi");
  s.atoms_per_psi = f.integer("atoms_per_psi", 1, 4096, 128);
  s.layers = f.integer("layers", 1, 64, 4);
  s.output = parse_output(f.string("output", {"rgb", "ycbcr422"}, std::string("rgb")));
  s.lambda = f.number("lambda", 0, 10, 0.01);
  const json* ds = f.raw("datasets");
  if (!ds || !ds->is_array() || ds->empty()) config_fail("datasets", "expected a non-empty array of {dir, spec}");
  for (std::size_t i = 0; i < ds->size(); ++i) {
    JsonFields d((*ds)[i], "datasets[" + std::to_string(i) + "]");
    s.datasets.push_back(simulate::DatasetRef::read(d));
    d.finish();
  }
  if (auto p = f.object("pairs")) {
    s.pairs.stride = p->integer("stride", 2, 64, 4);
    if (s.pairs.stride % 2) config_fail("pairs.stride", "must be even (CFA phase 0)");
    s.pairs.max_per_item = p->integer("max_per_item", 0, 10000000, 20000);
    s.pairs.srgb_weight = p->boolean("srgb_weight", true);
    s.pairs.transpose = p->boolean("transpose", false);
    p->finish();
  }
  s.pairs.output = s.output;
  if (s.pairs.transpose) {
    // A transposed capture is a capture of the transposed scene only when the optics and the CFA
    // are symmetric about the diagonal.
    if (s.output != Output::Rgb) config_fail("pairs.transpose", "needs output rgb (4:2:2 chroma is subsampled along x only)");
    if (s.camera.sensor.cfa != simulate::Cfa::RGGB && s.camera.sensor.cfa != simulate::Cfa::BGGR)
      config_fail("pairs.transpose", "the camera's CFA " + simulate::to_string(s.camera.sensor.cfa) + " is not its own transpose (RGGB and BGGR are)");
    if (!simulate::Optics(s.camera).radially_symmetric())  // the optics' own test: only defocus and spherical terms
      config_fail("pairs.transpose", "the camera's pupil is not radially symmetric (an astigmatism, coma or tilt term), "
                                     "so its PSFs are not their own transpose");
  }
  if (auto t = f.object("train")) {
    s.train.epochs = t->integer("epochs", 1, 10000, 20);
    s.train.batch = t->integer("batch", 1, 1 << 20, 256);
    s.train.optimizer = t->string("optimizer", {"adam", "sgd"}, std::string("adam"));
    s.train.learning_rate = t->number("learning_rate", 0, 10, 2e-4, true);
    s.train.decay = t->number("decay", 0, 1, 0.9, true);
    s.train.clip_norm = t->number("clip_norm", 0, 1e6, 1.0);
    s.train.max_steps = std::size_t(t->integer("max_steps", 0, 1 << 30, 0));
    t->finish();
  }
  s.train.seed = std::uint64_t(f.integer("seed", 0, 1 << 30, 1));
  s.pairs.seed = derive_seed(s.train.seed, 7);
  const bool has_init = f.has("init_from");
  s.init_from = f.string("init_from", {}, std::string());
  if (has_init && s.init_from.empty()) config_fail("init_from", "must name a trained LISTA model (leave the field out for the ISTA start)");
  f.finish();
  s.resolved = {{"name", s.name},
                {"camera", s.camera.name},
                {"dictionary", repo_relative(s.dictionary)},  // no machine's absolute path in a model
                {"psis", s.psis},
                {"atoms_per_psi", s.atoms_per_psi},
                {"layers", s.layers},
                {"output", to_string(s.output)},
                {"lambda", s.lambda},
                {"pairs", {{"stride", s.pairs.stride}, {"max_per_item", s.pairs.max_per_item}, {"srgb_weight", s.pairs.srgb_weight}}},
                {"train",
                 {{"epochs", s.train.epochs},
                  {"batch", s.train.batch},
                  {"optimizer", s.train.optimizer},
                  {"learning_rate", s.train.learning_rate},
                  {"decay", s.train.decay},
                  {"clip_norm", s.train.clip_norm},
                  {"max_steps", s.train.max_steps}}},
                {"seed", s.train.seed}};
  for (const auto& d : s.datasets) s.resolved["datasets"].push_back({{"dir", d.dir.string()}, {"spec", d.spec.string()}});
  if (s.pairs.transpose) s.resolved["pairs"]["transpose"] = true;  // absent when off: older specs keep their keys
  if (!s.init_from.empty()) {
    // The start model's weights are part of the spec: retraining it invalidates this one's checkpoint.
    const fs::path dir = resolve_model("lista", s.init_from);
    if (!fs::exists(dir / "network.json"))
      config_fail("init_from", "no LISTA model at " + dir.string() + " (train it first: scripts/train-lista.sh NAME)");
    s.resolved["init_from"] = {{"model", repo_relative(dir)}, {"network_sha256", sha256_file(dir / "network.json")}};
  }
  return s;
}

ListaTrainSpec load_lista_train_spec(const fs::path& file) {
  const json j = load_json_file(file.string());  // names the file itself when it is not JSON
  try {
    return parse_lista_train_spec(j);
  } catch (const ConfigError& e) {
    throw ConfigError(file.string() + ": " + e.what());
  }
}

Network deepen_network(const Network& net, int layers) {
  net.check();
  if (layers < net.layers()) throw UsageError("layers: the start model has " + std::to_string(net.layers()) + ", more than " + std::to_string(layers));
  if (layers > net.layers() && net.s.empty()) throw UsageError("init_from: a one-layer model has no S to repeat");
  Network n = net;
  while (n.layers() < layers) {
    n.s.push_back(net.s.back());
    n.theta.push_back(net.theta.back());
  }
  return n;
}

Network initial_network(const ListaTrainSpec& spec) {
  if (!spec.init_from.empty()) {
    const fs::path dir = resolve_model("lista", spec.init_from);
    const Network start = load_network(dir);
    // The start must be a network of this spec's problem: same camera, Psi values, code and output.
    const json& pv = start.provenance;
    auto differs = [&](const std::string& what) {
      return ConfigError("init_from: " + repo_relative(dir) + " was trained with another " + what + " than this spec");
    };
    if (pv.value("camera", json()) != spec.camera.to_json()) throw differs("camera");
    if (pv.value("psis", json()) != json(spec.psis)) throw differs("psis");
    if (start.code_size() != spec.atoms_per_psi * int(spec.psis.size())) throw differs("atoms_per_psi");
    if (start.output != spec.output) throw differs("output");
    if (start.layers() > spec.layers)
      throw ConfigError("init_from: " + repo_relative(dir) + " has " + std::to_string(start.layers()) + " layers, more than this spec's layers = " +
                        std::to_string(spec.layers));
    Network n = deepen_network(start, spec.layers);
    n.provenance.erase("training");
    n.provenance["init"] = {{"from", repo_relative(dir)}, {"layers", start.layers()},
                            {"network_sha256", spec.resolved.at("init_from").at("network_sha256")}};  // hashed once, by the parser
    return n;
  }
  const sparse::Dictionary full = sparse::load_dictionary(spec.dictionary);
  sparse::Dictionary d = full;
  if (spec.atoms_per_psi < full.size()) {
    const auto keep = sparse::lowest_frequency_atoms(full.atoms, full.patch, full.channels, spec.atoms_per_psi);
    d.atoms.resize(full.atoms.rows(), Eigen::Index(keep.size()));
    for (std::size_t i = 0; i < keep.size(); ++i) d.atoms.col(Eigen::Index(i)) = full.atoms.col(keep[i]);
  }
  const simulate::Optics optics(spec.camera);
  sparse::MultiFocusOptions mo;
  mo.psis = spec.psis;
  mo.context = sparse::context_from_dictionary(d);
  const sparse::MultiFocusDictionary mf(d, optics, mo);
  Network n = network_from_ista(ista_dictionary(mf, -1, spec.lambda), spec.layers, spec.output);
  n.provenance["camera"] = spec.camera.to_json();
  n.provenance["cfa"] = simulate::to_string(spec.camera.sensor.cfa);
  n.provenance["psis"] = spec.psis;
  n.provenance["atoms_per_psi"] = spec.atoms_per_psi;
  n.provenance["dropped_atoms"] = mf.dropped_atoms();
  n.provenance["dictionary"] = {{"dir", repo_relative(spec.dictionary)}, {"sha256", full.provenance.value("dictionary_sha256", "")}};
  return n;
}

Network train_lista(const ListaTrainSpec& spec, const fs::path& out, const fs::path& work, TrainReport* report) {
  // The start first: a start model that does not fit the spec fails before any dataset is built.
  const Network init = initial_network(spec);
  for (const auto& d : spec.datasets) simulate::ensure_dataset(d);
  if (spec.init_from.empty())
    spdlog::info("LISTA {}: ISTA start from {} ({} Psi x {} atoms, T = {})", spec.name, spec.dictionary.string(), spec.psis.size(),
                 spec.atoms_per_psi, spec.layers);
  else
    spdlog::info("LISTA {}: start from the trained {}, deepened to T = {}", spec.name, spec.init_from, spec.layers);
  TrainingPairs train, val;
  for (const auto& d : spec.datasets) {
    append_pairs(train, pairs_from_dataset(d.dir, "train", spec.camera.sensor.cfa, spec.pairs));
    PairOptions vo = spec.pairs;
    vo.seed = derive_seed(spec.pairs.seed, 99);
    try {
      append_pairs(val, pairs_from_dataset(d.dir, "test", spec.camera.sensor.cfa, vo));
    } catch (const UsageError&) {  // a set without a test split: no validation pairs from it
    }
  }
  spdlog::info("LISTA {}: {} training pairs, {} validation pairs, code size {}", spec.name, train.size(), val.size(), init.code_size());
  TrainOptions to = spec.train;
  to.checkpoint = work / (spec.name + ".checkpoint.pt");
  to.checkpoint_key = sha256_hex(spec.resolved.dump());
  TrainReport rep;
  Network net = train_network(init, train, val, to, &rep);
  net.provenance["training"] = {{"spec", spec.resolved},
                                {"train_pairs", train.size()},
                                {"validation_pairs", val.size()},
                                {"initial_validation_loss", rep.val_loss.front()},
                                {"final_validation_loss", rep.val_loss.back()},
                                {"final_train_loss", rep.train_loss.empty() ? 0.0 : rep.train_loss.back()},
                                {"seconds", rep.seconds},
                                {"resumed_from_epoch", rep.resumed_from_epoch},
                                {"threads", torch::get_num_threads()},
                                {"command", "phasebench train lista --spec <spec> --out " + out.string()}};
  for (const auto& d : spec.datasets) {
    const fs::path mf = d.dir / "manifest.json";
    net.provenance["training"]["datasets"].push_back({{"dir", d.dir.string()}, {"manifest_sha256", sha256_file(mf)}});
  }
  save_network(net, out);
  write_text_atomic(out / "loss.json", losses_json(rep).dump(1) + "\n");
  if (reports::gnuplot_available()) {
    reports::LinePlot plot;
    plot.title = "LISTA " + spec.name + ": loss per epoch";
    plot.xlabel = "epoch";
    plot.ylabel = "MSE (linear units^2)";
    plot.logy = true;
    reports::Series tr{"train", {}, {}, "linespoints"}, va{"validation", {}, {}, "linespoints"};
    for (std::size_t e = 0; e < rep.train_loss.size(); ++e) tr.x.push_back(double(e + 1)), tr.y.push_back(rep.train_loss[e]);
    for (std::size_t e = 0; e < rep.val_loss.size(); ++e) va.x.push_back(double(e)), va.y.push_back(rep.val_loss[e]);
    plot.series = {tr, va};
    reports::write_plot(plot, out / "loss.svg", false);
  }
  if (report) *report = rep;
  return net;
}

}  // namespace phasebench::lista
