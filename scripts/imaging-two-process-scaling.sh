#!/bin/bash
# The machine's own 2-core scaling for the low-rank imaging workload (issue 19): one 1-thread
# bench_imaging process alone, then two at once, then one process with 2 threads (yard map, 1e-4).
# Two independent processes show what the cores give; the 2-thread run what our parallel code gets.
cd "$(dirname "$0")/.."
T=$(mktemp -d)
B=build/release/benchmark/bench_imaging
F='BM_RealDepthLowRank/tolerance_digits:4/continuous:0/threads:1/scene:3'
$B --benchmark_filter="$F" --benchmark_repetitions=5 --benchmark_format=json --benchmark_out=$T/solo.json > /dev/null 2>&1
$B --benchmark_filter="$F" --benchmark_repetitions=5 --benchmark_format=json --benchmark_out=$T/duo1.json > /dev/null 2>&1 &
$B --benchmark_filter="$F" --benchmark_repetitions=5 --benchmark_format=json --benchmark_out=$T/duo2.json > /dev/null 2>&1 &
wait
$B --benchmark_filter='BM_RealDepthLowRank/tolerance_digits:4/continuous:0/threads:2/scene:3' --benchmark_repetitions=5 --benchmark_format=json --benchmark_out=$T/two.json > /dev/null 2>&1
/usr/bin/python3 - "$T" <<'P'
import json, sys
T = sys.argv[1]
def best(f):
    j=json.load(open(f)); return min(b['real_time'] for b in j['benchmarks'] if b.get('run_type')!='aggregate')
s,d1,d2,t=best(T + '/solo.json'), best(T + '/duo1.json'), best(T + '/duo2.json'), best(T + '/two.json')
print(f"solo {s:.1f} ms, two processes at once {d1:.1f} / {d2:.1f} ms -> machine scaling {2*s/max(d1,d2):.2f}x (throughput {s/d1+s/d2:.2f}x); one process 2 threads {t:.1f} ms -> {s/t:.2f}x")
P
rm -rf "$T"
