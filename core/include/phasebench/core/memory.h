#pragma once
// Process-wide allocator policy, set once at start by the programs (the CLI, the benchmark suites),
// never by a library call.
namespace phasebench {
// Large blocks come from the heap and freed memory stays there for the next block: glibc's default
// maps blocks over 128 kB to 32 MB afresh and returns them on free, so a pass that allocates and
// frees the same large tensors or chunks page-faults every one of them in again (zero-filled).
// Measured: LISTA's chunked restore about 10 % faster end to end; the FCN's full-HD convolutions
// 62-80 ms -> 35-42 ms (bench_fcn BM_FcnStage body, 2 threads).
void keep_freed_memory_for_reuse();
}  // namespace phasebench
