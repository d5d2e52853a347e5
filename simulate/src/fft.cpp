#include "fft.h"

#include <fftw3.h>

#include <cstring>
#include <map>
#include <mutex>
#include <new>

#include "phasebench/core/error.h"

namespace phasebench::simulate {

int fft_size(int n) {
  if (n <= 1) return 1;
  for (int m = n;; ++m) {
    int r = m;
    for (int p : {2, 3, 5, 7})
      while (r % p == 0) r /= p;
    if (r == 1) return m;
  }
}

namespace {
struct PlanPair {
  fftwf_plan r2c, c2r;
};
std::mutex& planner_mutex() {
  static std::mutex mu;
  return mu;
}
// Plans live until exit, then are destroyed (so leak checkers see every FFTW allocation freed).
struct PlanCache : std::map<std::pair<int, int>, PlanPair> {
  ~PlanCache() {
    for (auto& [size, p] : *this) {
      fftwf_destroy_plan(p.r2c);
      fftwf_destroy_plan(p.c2r);
    }
  }
};
const PlanPair& plans_for(int nx, int ny) {
  static PlanCache cache;
  std::lock_guard<std::mutex> lock(planner_mutex());
  auto it = cache.find({nx, ny});
  if (it != cache.end()) return it->second;
  // Plan on scratch arrays of the right alignment; execution uses the new-array interface.
  float* r = fftwf_alloc_real(std::size_t(nx) * ny);
  fftwf_complex* c = fftwf_alloc_complex(std::size_t(nx / 2 + 1) * ny);
  if (!r || !c) throw std::bad_alloc();
  PlanPair p;
  p.r2c = fftwf_plan_dft_r2c_2d(ny, nx, r, c, FFTW_ESTIMATE);
  p.c2r = fftwf_plan_dft_c2r_2d(ny, nx, c, r, FFTW_ESTIMATE);
  fftwf_free(r);
  fftwf_free(c);
  if (!p.r2c || !p.c2r) throw Error("FFTW could not plan a " + std::to_string(nx) + "x" + std::to_string(ny) + " transform");
  return cache.emplace(std::make_pair(nx, ny), p).first->second;
}
}  // namespace

FftWorkspace::FftWorkspace(int nx, int ny) : nx_(nx), ny_(ny) {
  if (nx < 1 || ny < 1) throw Error("FftWorkspace: bad size");
  real_ = fftwf_alloc_real(real_size());
  if (!real_) throw std::bad_alloc();
  std::memset(real_, 0, real_size() * sizeof(float));
  plan_ = &plans_for(nx, ny);
}

FftWorkspace::~FftWorkspace() {
  fftwf_free(real_);
  for (auto* s : spec_) fftwf_free(s);
}

std::complex<float>* FftWorkspace::spectrum(int slot) {
  if (slot < 0 || slot >= kSlots) throw Error("FftWorkspace: bad spectrum slot");
  if (!spec_[slot]) {
    spec_[slot] = reinterpret_cast<std::complex<float>*>(fftwf_alloc_complex(spectrum_size()));
    if (!spec_[slot]) throw std::bad_alloc();
  }
  return spec_[slot];
}

void FftWorkspace::forward(int slot) {
  auto* out = reinterpret_cast<fftwf_complex*>(spectrum(slot));
  // Out-of-place r2c preserves its input (FFTW's default for r2c plans).
  fftwf_execute_dft_r2c(static_cast<const PlanPair*>(plan_)->r2c, real_, out);
}

void FftWorkspace::inverse(int slot) {
  auto* in = reinterpret_cast<fftwf_complex*>(spectrum(slot));
  fftwf_execute_dft_c2r(static_cast<const PlanPair*>(plan_)->c2r, in, real_);
  const float s = 1.0f / float(real_size());
  for (std::size_t i = 0; i < real_size(); ++i) real_[i] *= s;
}

}  // namespace phasebench::simulate
