// The PSF bank of thesis-kowa (Psi -4:0.1:10, three channels) and one PSF.
#include <benchmark/benchmark.h>

#include "phasebench/core/parallel.h"
#include "phasebench/simulate/optics.h"
#include "phasebench/simulate/psfde.h"

using namespace phasebench;
using namespace phasebench::simulate;

static void BM_PsfBankThesisKowa(benchmark::State& st) {
  set_thread_count(int(st.range(0)));
  Optics o(load_camera("thesis-kowa"));
  for (auto _ : st) {
    // A fresh Optics each time would re-use the process-wide Hankel table cache; the first
    // iteration pays for the tables, later ones measure the steady state that dataset builds see.
    auto bank = o.psf_bank();
    benchmark::DoNotOptimize(bank);
  }
  st.counters["PSFs"] = double(o.config().psi_count() * 3);
}
BENCHMARK(BM_PsfBankThesisKowa)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

static void BM_OnePsfThesisKowa(benchmark::State& st) {
  set_thread_count(1);
  Optics o(load_camera("thesis-kowa"));
  o.psf_image(3.0);
  for (auto _ : st) benchmark::DoNotOptimize(o.psf_image(3.0));
}
BENCHMARK(BM_OnePsfThesisKowa)->Unit(benchmark::kMillisecond);

static void BM_OnePsfMftPath(benchmark::State& st) {
  set_thread_count(1);
  Optics o(load_camera("thesis-kowa"));
  o.force_mft(true);
  for (auto _ : st) benchmark::DoNotOptimize(o.channel_psf_raw(2, 3.0, 41));
}
BENCHMARK(BM_OnePsfMftPath)->Unit(benchmark::kMillisecond);

// Mask search: the same 200 two-ring candidates, merit over Psi = -4..10 (15 values), by brute force
// and by Appendix A's fast evaluator (precomputation included), one thread, no pruning.
static MaskSearchOptions search_options() {
  MaskSearchOptions opt;
  opt.rings = 2;
  opt.radius_step = 0.1;
  opt.phase_step = M_PI / 2;
  opt.max_candidates = 200;
  opt.prune = false;
  for (int p = -4; p <= 10; ++p) opt.psis.push_back(p);
  opt.grid = {24, 0.125};
  return opt;
}
static void BM_MaskSearchBrute(benchmark::State& st) {
  set_thread_count(1);
  auto base = load_camera("clear");
  for (auto _ : st) benchmark::DoNotOptimize(search_masks(base, search_options(), false));
  st.counters["candidates/s"] = benchmark::Counter(200.0 * st.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_MaskSearchBrute)->Unit(benchmark::kMillisecond)->UseRealTime();
static void BM_MaskSearchFast(benchmark::State& st) {
  set_thread_count(1);
  auto base = load_camera("clear");
  for (auto _ : st) benchmark::DoNotOptimize(search_masks(base, search_options(), true));
  st.counters["candidates/s"] = benchmark::Counter(200.0 * st.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_MaskSearchFast)->Unit(benchmark::kMillisecond)->UseRealTime();
