#pragma once
// Real 2-D FFTs through FFTW (single precision) for linear convolution.
//
// Plans are made once per size, under a lock (FFTW's planner is not thread-safe), with
// FFTW_ESTIMATE so the chosen algorithm -- and so every output bit -- does not depend on timing
// measurements. Each FftWorkspace owns aligned buffers, so every thread uses its own and executes
// the shared plans with FFTW's new-array interface.
#include <complex>
#include <cstddef>

namespace phasebench::simulate {

// Smallest n' >= n of the form 2^a 3^b 5^c 7^d (sizes FFTW handles fastest).
int fft_size(int n);

class FftWorkspace {
 public:
  FftWorkspace(int nx, int ny);  // transform size: nx columns, ny rows
  ~FftWorkspace();
  FftWorkspace(const FftWorkspace&) = delete;
  FftWorkspace& operator=(const FftWorkspace&) = delete;

  int nx() const { return nx_; }
  int ny() const { return ny_; }
  std::size_t real_size() const { return std::size_t(nx_) * ny_; }
  std::size_t spectrum_size() const { return std::size_t(nx_ / 2 + 1) * ny_; }

  float* real() { return real_; }  // nx * ny, row-major; the input of forward(), output of inverse()
  // An aligned spectrum buffer owned by this workspace (slot 0..kSlots-1).
  static constexpr int kSlots = 8;
  std::complex<float>* spectrum(int slot);

  // spectrum(slot) = FFT(real()); real() is preserved.
  void forward(int slot);
  // real() = IFFT(spectrum(slot)) / (nx * ny); spectrum(slot) is destroyed.
  void inverse(int slot);

 private:
  int nx_, ny_;
  float* real_ = nullptr;
  std::complex<float>* spec_[kSlots] = {};
  const void* plan_ = nullptr;
};

}  // namespace phasebench::simulate
