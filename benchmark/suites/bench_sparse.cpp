// Batch-OMP throughput (signals/s) at 64x192 and 64x576 (three sub-dictionaries), sparsity 8, against
// the Fig. 19 plain OMP; and a whole 768x512 blind EDOF restore at stride 2. The reference point of
// the issue: scikit-learn's orthogonal_mp_gram, about 7,800 signals/s at 64x192, sparsity 8.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <random>

#include "phasebench/core/image_io.h"
#include "phasebench/core/parallel.h"
#include "phasebench/methods/sparse/edof.h"
#include "phasebench/methods/sparse/omp.h"
#include "phasebench/simulate/capture.h"

using namespace phasebench;
using namespace phasebench::sparse;

namespace {
Eigen::MatrixXd random_matrix(int r, int c, unsigned seed) {
  std::mt19937_64 g(seed);
  std::normal_distribution<double> nd;
  Eigen::MatrixXd m(r, c);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = nd(g);
  return m;
}

void BM_BatchOmp(benchmark::State& state) {
  const int atoms = static_cast<int>(state.range(0));
  set_thread_count(static_cast<int>(state.range(1)));
  Eigen::MatrixXd d = random_matrix(64, atoms, 1);
  normalise_columns(d);
  const BatchOmp omp(d);
  const Eigen::MatrixXd x = random_matrix(64, 20000, 2);
  OmpOptions opt;
  opt.max_atoms = 8;
  for (auto _ : state) benchmark::DoNotOptimize(omp.encode(x, opt));
  state.counters["signals/s"] = benchmark::Counter(double(x.cols()) * state.iterations(), benchmark::Counter::kIsRate);
  set_thread_count(0);
}
BENCHMARK(BM_BatchOmp)->ArgsProduct({{192, 576}, {1, 2}})->ArgNames({"atoms", "threads"})->UseRealTime()->Unit(benchmark::kMillisecond);

void BM_PlainOmp(benchmark::State& state) {
  Eigen::MatrixXd d = random_matrix(64, 192, 1);
  normalise_columns(d);
  const Eigen::MatrixXd x = random_matrix(64, 500, 2);
  OmpOptions opt;
  opt.max_atoms = 8;
  for (auto _ : state)
    for (Eigen::Index i = 0; i < x.cols(); ++i) benchmark::DoNotOptimize(plain_omp(d, x.col(i), opt));
  state.counters["signals/s"] = benchmark::Counter(double(x.cols()) * state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PlainOmp)->UseRealTime()->Unit(benchmark::kMillisecond);

// Whole-image restore: kodim05 at Psi = 8 through thesis-kowa, blind over Psi {0, 4, 8}. The
// multi-focus dictionary is built once outside the loop, as a server restoring many frames would.
const simulate::Optics& kowa_optics() {
  static const simulate::Optics optics(simulate::load_camera("thesis-kowa"));
  return optics;
}
// The shipped dictionary `name` through thesis-kowa with learned context blur.
MultiFocusDictionary shipped_multifocus(const char* name, bool predict_dc) {
  const Dictionary sharp = load_dictionary(std::filesystem::path(PHASEBENCH_SOURCE_DIR) / "models/sparse" / name);
  MultiFocusOptions mo;
  mo.context = context_from_dictionary(sharp);
  mo.predict_dc = predict_dc;
  return MultiFocusDictionary(sharp, kowa_optics(), mo);
}
const MultiFocusDictionary& kodak_dictionary(bool predict_dc) {
  static const MultiFocusDictionary plain = shipped_multifocus("natural-192", false),
                                    predicted = shipped_multifocus("natural-192", true);
  return predict_dc ? predicted : plain;
}
const Image& kodak_raw() {
  static const Image raw = [] {
    const Image aif = read_linear_rgb(std::filesystem::path(PHASEBENCH_SHARED_DATA) / "kodak" / "kodim05.png");
    simulate::PsfCache psfs(kowa_optics());
    return simulate::simulate_capture(aif, simulate::constant_psi_map(kowa_optics().config(), aif.width, aif.height, 8), psfs,
                                      kowa_optics().config().sensor, {}, 1)
        .raw;
  }();
  return raw;
}

void BM_RestoreKodak(benchmark::State& state) {
  set_thread_count(static_cast<int>(state.range(1)));
  const MultiFocusDictionary& dict = kodak_dictionary(false);
  const Image& raw = kodak_raw();
  EdofOptions eo;
  eo.stride = static_cast<int>(state.range(0));
  EdofStats st;
  for (auto _ : state) benchmark::DoNotOptimize(restore_edof(raw, dict, eo, &st));
  state.counters["patches"] = double(st.patches);
  state.counters["mean_atoms"] = st.mean_atoms;
  set_thread_count(0);
}
BENCHMARK(BM_RestoreKodak)->ArgsProduct({{2, 1}, {1, 2}})->ArgNames({"stride", "threads"})->UseRealTime()->Unit(benchmark::kMillisecond);

// The same restore with the predicted patch DC and N DC back-projection steps (re-imaging the
// estimate through each used Psi per step), stride 2: what the two options cost beside the pursuit.
void BM_RestoreKodakDc(benchmark::State& state) {
  set_thread_count(static_cast<int>(state.range(1)));
  const MultiFocusDictionary& dict = kodak_dictionary(true);
  const Image& raw = kodak_raw();
  static simulate::PsfCache psfs(kowa_optics());
  EdofOptions eo;
  eo.dc_iterations = static_cast<int>(state.range(0));
  EdofStats st;
  for (auto _ : state) benchmark::DoNotOptimize(restore_edof(raw, dict, eo, &st, nullptr, nullptr, &psfs));
  state.counters["patches"] = double(st.patches);
  set_thread_count(0);
}
BENCHMARK(BM_RestoreKodakDc)->ArgsProduct({{0, 2}, {1, 2}})->ArgNames({"dc_iterations", "threads"})->UseRealTime()->Unit(benchmark::kMillisecond);

// The -p12 rows of reproduce sparse: 12-px patches (models/sparse/natural-384-p12-values, 384 atoms per
// sub-dictionary), at most 16 atoms a patch at the error gain 1.0, the predicted DC and two DC steps,
// stride 2; on the same raw (imaged in light; the time does not depend on the encoding).
void BM_RestoreKodakPatch12(benchmark::State& state) {
  set_thread_count(static_cast<int>(state.range(0)));
  static const MultiFocusDictionary dict = shipped_multifocus("natural-384-p12-values", true);
  const Image& raw = kodak_raw();
  static simulate::PsfCache psfs(kowa_optics());
  EdofOptions eo;
  eo.dc_iterations = 2;
  eo.max_atoms = 16;
  eo.error_gain = 1.0;
  EdofStats st;
  for (auto _ : state) benchmark::DoNotOptimize(restore_edof(raw, dict, eo, &st, nullptr, nullptr, &psfs));
  state.counters["patches"] = double(st.patches);
  state.counters["mean_atoms"] = st.mean_atoms;
  set_thread_count(0);
}
BENCHMARK(BM_RestoreKodakPatch12)->Arg(1)->Arg(2)->ArgName("threads")->UseRealTime()->Unit(benchmark::kMillisecond);
}  // namespace
