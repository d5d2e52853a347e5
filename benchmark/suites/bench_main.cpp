// The main of every benchmark suite: Google Benchmark's, after the allocator policy the CLI sets
// (core/memory.h), so that the suites time what a user's command runs.
#include <benchmark/benchmark.h>

#include "phasebench/core/memory.h"

int main(int argc, char** argv) {
  phasebench::keep_freed_memory_for_reuse();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
