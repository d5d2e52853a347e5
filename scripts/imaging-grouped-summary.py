#!/usr/bin/env python3
"""The grouped occlusion model's time against its error, on the five real depth maps.

Reads a Google Benchmark JSON with BM_RealDepthGrouped and BM_RealDepth (automatic algorithm) rows,
writes a Markdown table (time in ms and as a multiple of the linear model's time at the same thread
count; the largest error over the peak and the share of the occlusion effect missed, both against
the exact occlusion model). Reproduce (the committed numbers: reports/imaging/speed/grouped.md):

  build/release/benchmark/bench_imaging --benchmark_filter='BM_RealDepthGrouped|BM_RealDepth/occlusion:[01]/algorithm:0/' \\
      --benchmark_out=reports/imaging/speed/bench_imaging_grouped.json --benchmark_out_format=json
  scripts/imaging-grouped-summary.py reports/imaging/speed/bench_imaging_grouped.json > reports/imaging/speed/grouped.md
"""
import json
import re
import sys

SCENES = ["outdoor", "indoor", "jittered", "yard", "kitchen"]


def main():
    rows = json.load(open(sys.argv[1]))["benchmarks"]
    linear, grouped = {}, {}
    for r in rows:
        name = r["name"]
        args = dict(re.findall(r"(\w+):(\d+)", name))
        if name.startswith("BM_RealDepthGrouped/"):
            grouped[(int(args["group_bins"]), int(args["threads"]), int(args["scene"]))] = r
        elif name.startswith("BM_RealDepth/") and args.get("occlusion") == "0":
            linear[(int(args["threads"]), int(args["scene"]))] = r["real_time"]
    groups = sorted({g for g, _, _ in grouped})
    print("| group (bins) | " + " | ".join(SCENES) + " |")
    print("| --- |" + " --- |" * len(SCENES))
    for threads in (1, 2):
        print(f"| *{threads} thread{'s' if threads > 1 else ''}: linear model, ms* | " +
              " | ".join(f"{linear[(threads, s)]:.0f}" for s in range(len(SCENES))) + " |")
        for g in groups:
            cells = []
            for s in range(len(SCENES)):
                r = grouped[(g, threads, s)]
                cells.append(f"{r['real_time']:.0f} ({r['real_time'] / linear[(threads, s)]:.1f}×)")
            label = "1 (exact)" if g == 1 else "all (1000)" if g >= 141 else str(g)
            print(f"| {label} | " + " | ".join(cells) + " |")
    print("| *error against the exact model: max / peak, RMS share missed* | | | | | |")
    for g in groups:
        if g == 1:
            continue
        cells = [f"{grouped[(g, 1, s)]['max_err']:.4f}, {grouped[(g, 1, s)]['missed']:.3f}" for s in range(len(SCENES))]
        label = "all (1000)" if g >= 141 else str(g)
        print(f"| {label} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
