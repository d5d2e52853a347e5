#!/usr/bin/env python3
"""Paired PSNR differences between methods of one leaderboard run, with 95 % bootstrap intervals over
the items (10,000 resamples, seed 1), the same rule as scripts/lista-training-data.py. Standard
library only.
  scripts/paired-difference.py DIR/results.jsonl --dataset NAME A:B [C:D ...] [--json OUT]
prints, per pair, mean(A - B) [2.5 %, 97.5 %] and on how many items A is above B."""
import argparse
import json
import random


def interval(x, rng):
    means = sorted(sum(rng.choice(x) for _ in x) / len(x) for _ in range(10000))
    return [means[249], means[9749]]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("results")
    ap.add_argument("--dataset", required=True)
    ap.add_argument("--metric", default="psnr_db")
    ap.add_argument("--json")
    ap.add_argument("pairs", nargs="+")
    a = ap.parse_args()
    score = {}
    for line in open(a.results):
        r = json.loads(line)
        if r.get("dataset") == a.dataset and isinstance(r.get(a.metric), (int, float)):
            score.setdefault(r["item"], {})[r["method"]] = r[a.metric]
    if not score:
        raise SystemExit(f"paired-difference: no {a.metric} rows for dataset {a.dataset} in {a.results}")
    rng = random.Random(1)
    out = {}
    for p in a.pairs:
        if ":" not in p:
            raise SystemExit(f"paired-difference: a pair is A:B, got {p!r}")
        x, y = p.split(":", 1)
        items = sorted(i for i in score if x in score[i] and y in score[i])
        if not items:
            raise SystemExit(f"paired-difference: no item scores both {x} and {y}")
        d = [score[i][x] - score[i][y] for i in items]
        mean, ci = sum(d) / len(d), interval(d, rng)
        better = sum(v > 0 for v in d)
        out[p] = {"mean": mean, "ci95": ci, "better": better, "items": len(d)}
        print(f"{x} - {y}: {mean:+.3f} [{ci[0]:+.3f}, {ci[1]:+.3f}] ({better} of {len(d)} items better)")
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"results": a.results, "dataset": a.dataset, "metric": a.metric, "pairs": out}, f, indent=1)
            f.write("\n")


if __name__ == "__main__":
    main()
