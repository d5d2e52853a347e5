#!/usr/bin/env python3
"""How the rendered-scene rows of the leaderboard moved between a committed revision and the
current reports/leaderboard/leaderboard.json (README, render section: point sampling, 2026-12-18).
    scripts/leaderboard-shift.py [--baseline-rev 2c8812f] [--out reports/render/point-sampling-shift]
Writes OUT/shift.json and OUT/shift.md. Standard library only."""
import argparse, json, os, subprocess


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--baseline-rev", default="2c8812f", help="the last commit whose leaderboard held 1.5 px-filtered rows")
    ap.add_argument("--out", default="reports/render/point-sampling-shift")
    a = ap.parse_args()
    base = json.loads(subprocess.run(["git", "show", a.baseline_rev + ":reports/leaderboard/leaderboard.json"],
                                     stdout=subprocess.PIPE, text=True, check=True).stdout)
    cur = json.load(open("reports/leaderboard/leaderboard.json"))
    idx = lambda lb: {(e["dataset"], e["method"]): e for e in lb["entries"] if e["dataset"].startswith("render")}
    b, c = idx(base), idx(cur)
    rows = [{"dataset": k[0], "method": k[1], "metric": m, "committed": b[k]["metrics"][m]["mean"], "point_sampled": c[k]["metrics"][m]["mean"],
             "change": c[k]["metrics"][m]["mean"] - b[k]["metrics"][m]["mean"]}
            for k in sorted(c) if k in b for m in ("psnr_db", "ssim", "mad_psi") if m in c[k]["metrics"] and m in b[k]["metrics"]]
    res = {"protocol": "scripts/leaderboard-shift.py --baseline-rev %s: the rendered rows of reports/leaderboard/leaderboard.json "
                       "(the 4 quick scenes point-sampled) against the same rows at %s (the scenes rendered with Blender's 1.5 px filter)"
                       % (a.baseline_rev, a.baseline_rev), "rows": rows}
    os.makedirs(a.out, exist_ok=True)
    json.dump(res, open(os.path.join(a.out, "shift.json"), "w"), indent=1)
    lines = ["| dataset | method | metric | committed (1.5 px frames) | point-sampled | change |", "| --- | --- | --- | --- | --- | --- |"]
    lines += [f"| {r['dataset']} | {r['method']} | {r['metric']} | {r['committed']:.4g} | {r['point_sampled']:.4g} | {r['change']:+.3g} |" for r in rows]
    open(os.path.join(a.out, "shift.md"), "w").write("\n".join(lines) + "\n")
    print(len(rows), "rows")


if __name__ == "__main__":
    main()
