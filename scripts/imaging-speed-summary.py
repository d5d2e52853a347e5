#!/usr/bin/env python3
"""Summary of the coded-image speed measurements (issue 19) for reports/imaging/speed/: the best of the
repetitions of bench_imaging's real-depth cases (Google Benchmark JSON) beside the best of the SciPy
peer's runs on the same maps and kernels, as notes.json, a Markdown table and a gnuplot SVG.
Standard library only. Reproduce (2 cores, quiet machine; about 10 min):

  build/release/benchmark/bench_imaging --benchmark_filter='BM_RealDepth/occlusion:./algorithm:0/|BM_RealDepthLowRank/tolerance_digits:4/|BM_RealDepthLowRank/tolerance_digits:[35]/continuous:0/threads:1/' \\
      --benchmark_repetitions=5 --benchmark_format=json --benchmark_out=reports/imaging/speed/bench_imaging.json
  for m in render-outdoor render-indoor place-yard place-kitchen; do
    build/release/benchmark/export_imaging_case benchmark/data/$m-depth.exr /tmp/case-$m; done
  build/release/benchmark/export_imaging_case benchmark/data/render-outdoor-depth.exr /tmp/case-jittered --jitter 0.03
  for m in place-yard place-kitchen render-outdoor render-indoor jittered; do for i in 1 2 3 4 5; do
    /usr/bin/python3 benchmark/peers/scipy_layers.py /tmp/case-$m --threads 1; done; done > reports/imaging/speed/scipy_peer.jsonl
  build/release/benchmark/bench_imaging --benchmark_filter='BM_RealDepthLowRank/' \
      --benchmark_repetitions=5 --benchmark_format=json --benchmark_out=reports/imaging/speed/bench_imaging_lowrank.json
  scripts/imaging-speed-summary.py reports/imaging/speed
Time against image size: bench_imaging --benchmark_filter=BM_RealDepthSize --benchmark_repetitions=2
--benchmark_format=json --benchmark_out=reports/imaging/speed/bench_imaging_size.json (not summarised here).
(the second bench file re-measures all low-rank cases, 2026-12-17, after the low-rank path got its overlap-save
tiles: BM_RealDepthLowRank/ with --benchmark_repetitions=5; the later file's numbers replace the first's.)
Low-rank layout against tile side, threads and size: bench_imaging --benchmark_filter=BM_LowRankLayout
--benchmark_format=json --benchmark_out=reports/imaging/speed/lowrank_layout.json (not summarised here).
"""
import json
import os
import re
import subprocess
import sys

SCENES = ["outdoor", "indoor", "jittered", "yard", "kitchen"]  # bench_imaging's scene index order
PEER_CASE = {"outdoor": "render-outdoor", "indoor": "render-indoor", "jittered": "jittered", "yard": "place-yard",
             "kitchen": "place-kitchen"}


def main():
    out = sys.argv[1]
    # Every bench_imaging*.json in the folder, in name order (a case re-measured in a later file: that file's best).
    files = sorted(f for f in os.listdir(out)
                   if f.startswith("bench_imaging") and f.endswith(".json") and not f.endswith("_size.json"))
    benches = [json.load(open(os.path.join(out, f))) for f in files]
    bench = benches[0]
    best = {}
    for bj in benches:
        mine = {}
        for b in bj["benchmarks"]:
            if b.get("run_type") == "aggregate":
                continue
            key = re.sub(r"/min_time:.*$", "", b["run_name"])
            mine[key] = min(mine.get(key, 1e18), b["real_time"] / 1000.0)
        best.update(mine)  # a case re-measured in a later file: the later file's best
    peer = {}
    for line in open(os.path.join(out, "scipy_peer.jsonl")):
        j = json.loads(line)
        case = os.path.basename(j["case"]).replace("case-", "")
        peer[case] = min(peer.get(case, 1e18), j["scipy_seconds"])

    def t(name):
        return best.get(name)

    rows = {}
    for i, s in enumerate(SCENES):
        r = {"scipy_1": peer.get(PEER_CASE[s])}
        for th in (1, 2):
            r[f"linear_{th}"] = t(f"BM_RealDepth/occlusion:0/algorithm:0/threads:{th}/scene:{i}")
            r[f"occlusion_{th}"] = t(f"BM_RealDepth/occlusion:1/algorithm:0/threads:{th}/scene:{i}")
            r[f"lowrank_{th}"] = t(f"BM_RealDepthLowRank/tolerance_digits:4/continuous:0/threads:{th}/scene:{i}")
            r[f"continuous_{th}"] = t(f"BM_RealDepthLowRank/tolerance_digits:4/continuous:1/threads:{th}/scene:{i}")
        for d in (3, 5):
            r[f"lowrank_1e-{d}_1"] = t(f"BM_RealDepthLowRank/tolerance_digits:{d}/continuous:0/threads:1/scene:{i}")
        sp = r["scipy_1"]
        r["speedup_linear_1"] = sp / r["linear_1"] if sp and r["linear_1"] else None
        r["speedup_lowrank_1"] = sp / r["lowrank_1"] if sp and r["lowrank_1"] else None
        r["occlusion_over_linear_1"] = r["occlusion_1"] / r["linear_1"] if r["occlusion_1"] and r["linear_1"] else None
        for m in ("linear", "occlusion", "lowrank", "continuous"):
            a, b2 = r.get(f"{m}_1"), r.get(f"{m}_2")
            r[f"threads_{m}"] = a / b2 if a and b2 else None
        rows[s] = r
    notes = {"context": bench.get("context", {}), "scenes": rows,
             "note": "seconds, best of the repetitions; SciPy: benchmark/peers/scipy_layers.py, one worker"}
    json.dump(notes, open(os.path.join(out, "notes.json"), "w"), indent=1)

    def f(v, p=2):
        return "–" if v is None else f"{v:.{p}f}"

    lines = ["| 1 thread, seconds | " + " | ".join(SCENES) + " |", "| --- |" + " --- |" * len(SCENES)]
    for label, key in [("SciPy per-bin bounding box", "scipy_1"), ("linear, exact kernels (tiles)", "linear_1"),
                       ("linear, low-rank 1e-4", "lowrank_1"), ("linear, low-rank 1e-4, continuous Psi", "continuous_1"),
                       ("occlusion (tiles)", "occlusion_1")]:
        lines.append(f"| {label} | " + " | ".join(f(rows[s][key]) for s in SCENES) + " |")
    lines.append("| speed-up over SciPy: exact / low-rank | " +
                 " | ".join(f"{f(rows[s]['speedup_linear_1'], 1)}× / {f(rows[s]['speedup_lowrank_1'], 1)}×" for s in SCENES) + " |")
    lines.append("| 1 → 2 threads: linear / occlusion / low-rank | " +
                 " | ".join(f"{f(rows[s]['threads_linear'])} / {f(rows[s]['threads_occlusion'])} / {f(rows[s]['threads_lowrank'])}"
                            for s in SCENES) + " |")
    open(os.path.join(out, "speed.md"), "w").write("\n".join(lines) + "\n")
    print("\n".join(lines))

    dat = os.path.join(out, "speed.dat")
    with open(dat, "w") as fh:
        for s in SCENES:
            r = rows[s]
            fh.write(f"{s} " + " ".join(f(r[k], 4) for k in ("scipy_1", "linear_1", "lowrank_1", "continuous_1", "occlusion_1")) + "\n")
    gp = f"""set terminal svg size 820,420 font 'sans,11'
set output '{os.path.join(out, 'speed.svg')}'
set title 'Coded image 1024x512, thesis-kowa, 1 thread (best of 5): lower is better'
set ylabel 'seconds (log)'
set logscale y
set style data histograms
set style histogram cluster gap 1
set style fill solid 0.8 border -1
set key top left
set grid ytics
plot '{dat}' using 2:xtic(1) title 'SciPy per-bin', '' using 3 title 'linear exact', '' using 4 title 'linear low-rank 1e-4', \\
     '' using 5 title 'low-rank continuous', '' using 6 title 'occlusion'
"""
    try:
        subprocess.run(["gnuplot"], input=gp, text=True, check=True)
    except (OSError, subprocess.CalledProcessError) as e:
        print(f"imaging-speed-summary: no plot ({e})", file=sys.stderr)
    if os.path.exists(os.path.join(out, "speed.svg")):
        os.remove(dat)


if __name__ == "__main__":
    main()
