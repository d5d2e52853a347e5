#!/usr/bin/env python3
"""LISTA's training data as a lever (issue 16): paired differences over the 16 Kodak images between
the models of configs/suites/lista-training-data.json, with 95 % bootstrap intervals (10,000
resamples of the images, seed 1). Standard library only. Reproduce (about 20 min on the 2 cores):

  build/release/apps/phasebench render --preset fcn --count 60 --out out/render-fcn         # the renders (15.7 min)
  build/release/apps/phasebench render --preset fcn --count 180 --out out/render-fcn180     # for the 180-render point
  for n in t4-table2-natural t8-table2-natural t4-table2-renders180; do
    build/release/apps/phasebench --seed 1 train lista --spec configs/lista/experiments/$n.json --out out/lista-exp/$n; done
  build/release/apps/phasebench bench --suite configs/suites/lista-training-data.json --out reports/lista/training-data
  scripts/lista-training-data.py reports/lista/training-data

Writes notes.json and summary.md beside the leaderboard."""
import json
import os
import random
import sys

PAIRS = [("lista-t4-renders60", "lista-t4-natural"), ("lista-t8-renders60", "lista-t8-natural"),
         ("lista-t8-renders60", "lista-t4-renders60"), ("lista-t4-renders180", "lista-t4-renders60"),
         ("lista-t4-renders60", "raw-demosaiced"), ("lista-t8-renders60", "raw-demosaiced"),
         ("lista-t4-natural", "raw-demosaiced")]


def interval(x, rng):
    means = sorted(sum(rng.choice(x) for _ in x) / len(x) for _ in range(10000))
    return [means[249], means[9749]]


def main():
    out = sys.argv[1]
    psnr = {}
    for line in open(os.path.join(out, "results.jsonl")):
        r = json.loads(line)
        if isinstance(r.get("psnr_db"), (int, float)):
            psnr.setdefault(r["item"], {})[r["method"]] = r["psnr_db"]
    items = sorted(psnr)
    means = {m: sum(psnr[i][m] for i in items) / len(items) for m in psnr[items[0]]}
    rng = random.Random(1)
    diffs = {}
    for a, b in PAIRS:
        x = [psnr[i][a] - psnr[i][b] for i in items]
        diffs[f"{a} - {b}"] = {"mean_db": sum(x) / len(x), "ci95": interval(x, rng), "better_items": sum(v > 0 for v in x),
                               "items": len(x)}
    notes = {"suite": "configs/suites/lista-training-data.json", "items": items, "psnr_db_mean": means,
             "paired_differences": diffs, "bootstrap": "10000 resamples of the images, seed 1, 2.5/97.5 percentiles"}
    open(os.path.join(out, "notes.json"), "w").write(json.dumps(notes, indent=1) + "\n")
    md = ["| paired difference (16 Kodak, Psi = 8, thesis-table2) | mean dB [95 % CI] | images better |", "| --- | --- | --- |"]
    for k, v in diffs.items():
        md.append(f"| {k} | {v['mean_db']:+.2f} [{v['ci95'][0]:+.2f}, {v['ci95'][1]:+.2f}] | {v['better_items']} / {v['items']} |")
    open(os.path.join(out, "summary.md"), "w").write("\n".join(md) + "\n")
    print("\n".join(md))


if __name__ == "__main__":
    main()
