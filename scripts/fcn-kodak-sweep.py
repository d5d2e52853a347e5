#!/usr/bin/env python3
"""Depth on real photographic texture at known Psi (issue 15 item 4): the 16 Kodak images, each
imaged at a uniform Psi = -4 ... 10 through thesis-kowa (configs/datasets/kodak-psi-sweep.json,
evaluation only), scored for the fixed-mask FCNs (180- and 60-scene models), sparse depth and a
constant guess by the harness.

  build/release/apps/phasebench bench --suite configs/suites/fcn-kodak-sweep.json --out out/fcn-kodak-sweep
  scripts/fcn-kodak-sweep.py [out/fcn-kodak-sweep]

Writes reports/fcn/kodak-sweep/{leaderboard.json, leaderboard.md, summary.md, depth_error_vs_psi.svg}."""
import json, os, shutil, sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def main():
    src = os.path.join(ROOT, sys.argv[1] if len(sys.argv) > 1 else "out/fcn-kodak-sweep")
    dst = os.path.join(ROOT, "reports", "fcn", "kodak-sweep")
    os.makedirs(dst, exist_ok=True)
    for f in ["leaderboard.json", "leaderboard.md"]:
        shutil.copy(os.path.join(src, f), dst)
    svg = os.path.join(src, "kodak-psi-sweep_depth_error_vs_psi.svg")
    if os.path.exists(svg):
        shutil.copy(svg, os.path.join(dst, "depth_error_vs_psi.svg"))
    lb = json.load(open(os.path.join(dst, "leaderboard.json")))
    ent = {e["method"]: e for e in lb["entries"] if e["dataset"] == "kodak-psi-sweep"}
    methods = [m for m in ["fcn-fixed-mask-180", "fcn-fixed-mask", "sparse-depth", "constant-psi"] if m in ent]
    psis = [b["psi"] for b in ent[methods[0]]["by_psi"]]
    lines = ["# Depth on the 16 Kodak images at a uniform Psi = -4 ... 10 (thesis-kowa, AWGN 3 DN)", "",
             "`scripts/fcn-kodak-sweep.py`; MAD in Psi over all pixels, mean over the 240 items [95 % bootstrap].", "",
             "| method | MAD Ψ [95 %] | s/MP | " + " | ".join(f"Ψ {p:g}" for p in psis) + " |",
             "| --- | --- | --- | " + " | ".join("---" for _ in psis) + " |"]
    for m in methods:
        e = ent[m]
        mad = e["metrics"]["mad_psi"]
        by = {b["psi"]: b["mad_psi"] for b in e["by_psi"]}
        lines.append(f"| {m} | {mad['mean']:.2f} [{mad['ci95'][0]:.2f}, {mad['ci95'][1]:.2f}] | {e['seconds_per_megapixel']['mean']:.3f} | " +
                     " | ".join(f"{by.get(p, float('nan')):.2f}" for p in psis) + " |")
    for fcn in [m for m in methods if m.startswith("fcn") and "sparse-depth" in ent]:
        f = {b["psi"]: b["mad_psi"] for b in ent[fcn]["by_psi"]}
        s = {b["psi"]: b["mad_psi"] for b in ent["sparse-depth"]["by_psi"]}
        wins = [p for p in psis if f[p] < s[p]]
        lines += ["", f"{fcn} is better than sparse-depth at {len(wins)} of {len(psis)} Psi values: " + ", ".join(f"{p:g}" for p in wins) + "."]
    open(os.path.join(dst, "summary.md"), "w").write("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
