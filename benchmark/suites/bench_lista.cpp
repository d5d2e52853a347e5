// LISTA inference (methods/lista): a whole raw image restored at stride 2 (patch extraction, the
// batched GEMMs, overlap averaging), 768x512 (the Kodak size of Table 2) and full HD, T = 4 and 8,
// the uniform-Psi code size (128) and the blind one (3 x 64); and the network pass alone. Goal of
// the issue: T = 4 at 768x512 in <= 0.19 s (the thesis's FPGA) and full HD in < 1 s on 2 cores.
// The weights are the ISTA start (timing does not depend on their values: every product is dense).
#include <benchmark/benchmark.h>

#include <filesystem>
#include <map>
#include <tuple>

#include "phasebench/core/parallel.h"
#include "phasebench/core/rng.h"
#include "phasebench/methods/lista/fixed_point.h"
#include "phasebench/methods/lista/restore.h"

using namespace phasebench;

namespace {
const lista::Network& network(int layers, int atoms_per_psi, int psis) {
  static std::map<std::tuple<int, int, int>, lista::Network> cache;
  auto key = std::make_tuple(layers, atoms_per_psi, psis);
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  static const simulate::Optics optics(simulate::load_camera("thesis-kowa"));
  sparse::Dictionary d = sparse::load_dictionary(std::filesystem::path(PHASEBENCH_SOURCE_DIR) / "models/sparse/natural-192");
  d.atoms.conservativeResize(Eigen::NoChange, atoms_per_psi);
  sparse::MultiFocusOptions mo;  // zero-context blur: enough for timing
  mo.psis = psis == 1 ? std::vector<double>{8} : std::vector<double>{0, 4, 8};
  const sparse::MultiFocusDictionary mf(d, optics, mo);
  return cache[key] = lista::network_from_ista(lista::ista_dictionary(mf, -1, 0.01), layers, lista::Output::Rgb);
}

Image random_raw(int w, int h) {
  Rng rng(5);
  Image raw(w, h, 1);
  for (float& v : raw.data) v = float(0.2 + 0.6 * rng.uniform());
  return raw;
}

// Args: width, height, layers, atoms per Psi, Psi count, threads.
void BM_ListaRestore(benchmark::State& state) {
  const auto& net = network(int(state.range(2)), int(state.range(3)), int(state.range(4)));
  set_thread_count(int(state.range(5)));
  const Image raw = random_raw(int(state.range(0)), int(state.range(1)));
  for (auto _ : state) benchmark::DoNotOptimize(lista::restore_lista(raw, net, simulate::Cfa::RGGB, {}));
  state.counters["code_size"] = net.code_size();
  state.counters["Mpx/s"] = benchmark::Counter(double(raw.width) * raw.height * 1e-6 * double(state.iterations()),
                                               benchmark::Counter::kIsRate);
  set_thread_count(0);
}
BENCHMARK(BM_ListaRestore)
    ->ArgNames({"w", "h", "T", "atoms", "psis", "threads"})
    ->Args({768, 512, 4, 128, 1, 2})
    ->Args({768, 512, 8, 128, 1, 2})
    ->Args({768, 512, 4, 64, 3, 2})
    ->Args({768, 512, 8, 64, 3, 2})
    ->Args({768, 512, 4, 128, 1, 1})
    ->Args({1920, 1080, 4, 128, 1, 2})
    ->Args({1920, 1080, 8, 128, 1, 2})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// The network alone on the 96,393 stride-2 patches of a 768x512 image.
void BM_ListaForward(benchmark::State& state) {
  const auto& net = network(int(state.range(0)), 128, 1);
  set_thread_count(int(state.range(1)));
  Rng rng(3);
  Eigen::MatrixXf y(64, 96393);
  for (Eigen::Index i = 0; i < y.size(); ++i) y.data()[i] = float(0.1 * rng.normal());
  for (auto _ : state) benchmark::DoNotOptimize(lista::lista_forward(net, y));
  state.counters["patches/s"] = benchmark::Counter(double(y.cols()) * double(state.iterations()), benchmark::Counter::kIsRate);
  set_thread_count(0);
}
BENCHMARK(BM_ListaForward)->ArgNames({"T", "threads"})->ArgsProduct({{4, 8}, {1, 2}})->UseRealTime()->Unit(benchmark::kMillisecond);

// The fixed-point emulation (accuracy tool, not a fast path): 8192 patches.
void BM_ListaFixedPoint(benchmark::State& state) {
  const auto& net = network(4, 128, 1);
  Rng rng(3);
  Eigen::MatrixXf y(64, 8192);
  for (Eigen::Index i = 0; i < y.size(); ++i) y.data()[i] = float(0.1 * rng.normal());
  const lista::FixedPointNetwork q(net, y);
  for (auto _ : state) benchmark::DoNotOptimize(q.forward(y));
  state.counters["patches/s"] = benchmark::Counter(double(y.cols()) * double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ListaFixedPoint)->UseRealTime()->Unit(benchmark::kMillisecond);
}  // namespace
