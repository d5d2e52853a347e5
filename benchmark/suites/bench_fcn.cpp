// FCN depth inference (methods/fcn) on a whole raw frame: full HD (1920x1080, the thesis's 0.22 s
// on a Titan X GPU is the goal on 2 CPU cores) and 1024x512 (the sensor of thesis-kowa), discrete
// and continuous output, 1 and 2 LibTorch threads. The shipped default model; timing does not
// depend on the weights' values (every convolution is dense), so a fresh network of the same
// architecture stands in when the model folder is missing, and the suite says so.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "phasebench/core/rng.h"
#include "phasebench/methods/fcn/network.h"

using namespace phasebench;

namespace {
fcn::DepthModel& model() {
  static fcn::DepthModel m = [] {
    const auto dir = fcn::default_model_dir();
    if (std::filesystem::exists(dir / "model.json")) return fcn::load_model(dir);
    fcn::NetSpec spec = fcn::NetSpec::from_json(nlohmann::json::object());
    fcn::DepthModel f{fcn::DepthNet(spec), simulate::load_camera("thesis-kowa"), true, {}, {}, false};
    f.net->eval();
    std::fprintf(stderr, "bench_fcn: %s missing; timing an untrained network of the default architecture\n", dir.c_str());
    return f;
  }();
  return m;
}

Image random_raw(int w, int h) {
  Rng rng(5);
  Image raw(w, h, 1);
  for (float& v : raw.data) v = float(0.2 + 0.6 * rng.uniform());
  return raw;
}

void BM_FcnDepth(benchmark::State& st) {
  const int w = int(st.range(0)), h = int(st.range(1)), threads = int(st.range(3));
  const fcn::Output out = st.range(2) ? fcn::Output::Continuous : fcn::Output::Discrete;
  const Image raw = random_raw(w, h);
  fcn::DepthModel& m = model();
  fcn::estimate_depth(m, raw, out, threads);  // warm: allocations, oneDNN primitives
  for (auto _ : st) benchmark::DoNotOptimize(fcn::estimate_depth(m, raw, out, threads).psi.data.data());
  st.counters["Mpix/s"] = benchmark::Counter(double(w) * h * 1e-6, benchmark::Counter::kIsIterationInvariantRate);
  st.SetLabel(std::string(out == fcn::Output::Continuous ? "continuous" : "discrete") + ", " + std::to_string(threads) + " thread(s)");
}
BENCHMARK(BM_FcnDepth)
    ->ArgNames({"w", "h", "continuous", "threads"})
    ->Args({1920, 1080, 1, 2})
    ->Args({1920, 1080, 0, 2})
    ->Args({1920, 1080, 1, 1})
    ->Args({1024, 512, 1, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(2.0);
// The stages of a full-HD pass (estimate_depth runs 0, 4, 5, then 6 twice (Psi and confidence) for
// the continuous output or 7 for the discrete), to see where the time goes (2 threads, eval mode).
void BM_FcnStage(benchmark::State& st) {
  torch::set_num_threads(2);
  c10::InferenceMode inference;
  fcn::DepthModel& m = model();
  m.net->eval();
  const Image raw = random_raw(1920, 1080);
  const torch::Tensor x = fcn::raw_tensor(raw), normalised = fcn::exposure_normalised(x);
  const torch::Tensor scores = m.net->inference_scores(x), low = torch::softmax(scores, 1);
  const std::int64_t H = x.size(2), W = x.size(3);
  const int stage = int(st.range(0));
  for (auto _ : st) {
    torch::Tensor r;
    if (stage == 0) r = fcn::raw_tensor(raw);                                 // the padded input tensor
    if (stage == 1) r = fcn::exposure_normalised(x);                          // exposure normalisation (inference loop)
    if (stage == 2) r = m.net->scores(x);                                     // scores, batch norm as its own layers
    if (stage == 3) r = m.net->body->forward(normalised);                     // those convolutions alone
    if (stage == 4) r = m.net->inference_scores(x);                           // scores, batch norm folded
    if (stage == 5) r = torch::softmax(scores, 1);                            // softmax at stride 16
    if (stage == 6) r = fcn::upsample16_inference(m.net->regress(low), H, W); // continuous: one map x16
    if (stage == 7) r = fcn::upsampled_arg_max(low, H, W).first;              // discrete: fused interpolation + arg max
    if (stage == 8) r = std::get<1>(fcn::upsample16(low, H, W).permute({0, 2, 3, 1}).contiguous().max(-1));  // the same by tensor ops
    if (stage == 9) r = fcn::upsample16(m.net->regress(low), H, W);          // psi x16 by tensor ops
    benchmark::DoNotOptimize(r.data_ptr());
  }
  st.SetLabel(std::vector<std::string>{"raw tensor", "exposure normalisation", "scores (batch norm unfolded)", "body convolutions (unfolded)",
                                       "scores (batch norm folded)", "softmax", "psi x16", "arg max of 15 maps x16, fused", "15 maps x16 + arg max, tensor ops", "psi x16, tensor ops"}[std::size_t(stage)]);
}
BENCHMARK(BM_FcnStage)->DenseRange(0, 9)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(1.0);
}  // namespace
