#include "phasebench/core/parallel.h"

#include <dlfcn.h>
#include <omp.h>

#include <thread>

namespace phasebench {
namespace {
int g_threads = 0;

struct OpenBlasThreads {
  void (*set)(int) = nullptr;
  int (*get)() = nullptr;
  OpenBlasThreads() {
    set = reinterpret_cast<void (*)(int)>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"));
    get = reinterpret_cast<int (*)()>(dlsym(RTLD_DEFAULT, "openblas_get_num_threads"));
    if (!set || !get) set = nullptr, get = nullptr;
  }
};
const OpenBlasThreads& openblas() {
  static const OpenBlasThreads o;
  return o;
}
}  // namespace

void set_thread_count(int n) {
  if (n <= 0) n = static_cast<int>(std::thread::hardware_concurrency());
  if (n <= 0) n = 1;
  g_threads = n;
  omp_set_num_threads(n);
}
int thread_count() { return g_threads > 0 ? g_threads : omp_get_max_threads(); }

BlasSingleThread::BlasSingleThread() {
  if (openblas().get) {
    saved_ = openblas().get();
    openblas().set(1);
  }
}
BlasSingleThread::~BlasSingleThread() {
  if (openblas().set && saved_ > 0) openblas().set(saved_);
}
}  // namespace phasebench
