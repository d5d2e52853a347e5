#pragma once
// Thread count for the whole process (OpenMP regions and FFTW plans).
namespace phasebench {
void set_thread_count(int n);  // n <= 0: all cores
int thread_count();

// While alive, the BLAS runs each call on the calling thread only: for code that already splits its
// work over OpenMP threads and gives each a GEMM of its own (two thread pools fighting over two
// cores cost more than they give). OpenBLAS is asked through its openblas_set_num_threads, looked up
// at run time so that any other BLAS behind libblas.so.3 still links (and is left alone).
class BlasSingleThread {
 public:
  BlasSingleThread();
  ~BlasSingleThread();
  BlasSingleThread(const BlasSingleThread&) = delete;
  BlasSingleThread& operator=(const BlasSingleThread&) = delete;

 private:
  int saved_ = 0;
};
}  // namespace phasebench
