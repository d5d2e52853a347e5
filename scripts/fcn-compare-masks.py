#!/usr/bin/env python3
"""Learned mask vs the thesis's fixed two-ring mask vs a clear aperture (issue 15 item 3).

Each shipped FCN model (models/fcn/{default,fixed-mask,clear-aperture}) is scored with `fcn evaluate`
on the held-out scenes of its own images set (the same rendered scenes and quarter turns, imaged
through that model's camera; the set named in its training.json). The interval is a paired
percentile bootstrap over held-out *scenes* (a scene's four quarter turns move together; 10000
resamples, seed 1): MAD in Psi of the continuous output, pixel-weighted, and the relative change of
the learned and clear apertures against the fixed mask (the thesis: learned 5-10 % lower).

  scripts/fcn-compare-masks.py [--skip-evaluate]

Writes models/fcn/NAME/validation/ (fcn evaluate) and reports/fcn/mask_comparison.{json,md}."""
import argparse, json, os, random, subprocess, sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
B = os.path.join(ROOT, "build", "release", "apps", "phasebench")
MODELS = [("learned", "default"), ("fixed", "fixed-mask"), ("clear", "clear-aperture")]


def per_scene(ev):
    scenes = {}
    for it in ev["items"]:
        s = scenes.setdefault(it["source"] or it["id"], [0.0, 0])
        s[0] += it["mad_psi"] * it["pixels"]
        s[1] += it["pixels"]
    return scenes


def pct(v, q):
    v = sorted(v)
    return v[min(len(v) - 1, max(0, int(round(q * (len(v) - 1)))))]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--skip-evaluate", action="store_true", help="use the validation/evaluation.json already written")
    ap.add_argument("--resamples", type=int, default=10000)
    a = ap.parse_args()
    evs, names = {}, []
    for label, name in MODELS:
        mdir = os.path.join(ROOT, "models", "fcn", name)
        if not os.path.exists(os.path.join(mdir, "training.json")):
            print(f"compare masks: {name} not trained, skipped")
            continue
        tr = json.load(open(os.path.join(mdir, "training.json")))
        images = tr["fcn"]["images_set"]["dir"]
        val = os.path.join(mdir, "validation")
        if not a.skip_evaluate:
            r = subprocess.run([B, "--log-level", "warn", "fcn", "evaluate", "--model", mdir, "--images", os.path.join(ROOT, images),
                                "--split", "test", "--out", val], cwd=ROOT)
            if r.returncode:
                sys.exit(f"compare masks: fcn evaluate {name} failed")
        evs[label] = json.load(open(os.path.join(val, "evaluation.json")))
        names.append(label)
    if "fixed" not in evs:
        sys.exit("compare masks: the fixed-mask model is the reference and is missing")
    scenes = {k: per_scene(v) for k, v in evs.items()}
    ids = sorted(scenes["fixed"])
    for k in names:
        if sorted(scenes[k]) != ids:
            sys.exit(f"compare masks: {k} was validated on other scenes than the fixed mask")
    rng = random.Random(1)
    mad = {k: [] for k in names}
    rel = {k: [] for k in names if k != "fixed"}
    full = {k: sum(scenes[k][s][0] for s in ids) / sum(scenes[k][s][1] for s in ids) for k in names}
    for _ in range(a.resamples):
        pick = [rng.choice(ids) for _ in ids]
        m = {k: sum(scenes[k][s][0] for s in pick) / sum(scenes[k][s][1] for s in pick) for k in names}
        for k in names:
            mad[k].append(m[k])
        for k in rel:
            rel[k].append(100 * (m[k] - m["fixed"]) / m["fixed"])
    res = {"command": "scripts/fcn-compare-masks.py", "held_out_scenes": len(ids),
           "items": len(evs["fixed"]["items"]), "bootstrap": {"over": "held-out scenes", "resamples": a.resamples, "seed": 1},
           "models": {}}
    for label, name in MODELS:
        if label not in evs:
            continue
        e = evs[label]
        row = {"model": "models/fcn/" + name, "mad_psi_continuous": full[label],
               "mad_psi_ci95": [pct(mad[label], 0.025), pct(mad[label], 0.975)],
               "mad_psi_discrete": e["mad_psi_discrete"], "top1": e["top1"], "within1": e["within1"],
               "mape_percent_continuous": e.get("mape_percent_continuous"), "mad_psi_textured": e["mad_psi_textured"],
               "mad_psi_textureless": e["mad_psi_textureless"], "mad_psi_edge": e["mad_psi_edge"],
               "mad_psi_interior": e["mad_psi_interior"]}
        if label in rel:
            row["change_vs_fixed_percent"] = {"mean": 100 * (full[label] - full["fixed"]) / full["fixed"],
                                              "ci95": [pct(rel[label], 0.025), pct(rel[label], 0.975)]}
        res["models"][label] = row
    os.makedirs(os.path.join(ROOT, "reports", "fcn"), exist_ok=True)
    open(os.path.join(ROOT, "reports", "fcn", "mask_comparison.json"), "w").write(json.dumps(res, indent=1) + "\n")
    lines = [f"# FCN: learned vs fixed mask vs clear aperture ({len(ids)} held-out scenes, {res['items']} frames)", "",
             "`scripts/fcn-compare-masks.py`; 95 % intervals: paired bootstrap over held-out scenes.", "",
             "| aperture | MAD Ψ (continuous) [95 %] | change vs fixed [95 %] | top-1 | ±1 | MAPE | MAD textured / textureless | MAD edge / interior |",
             "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for label, row in res["models"].items():
        ch = row.get("change_vs_fixed_percent")
        chs = f"{ch['mean']:+.1f} % [{ch['ci95'][0]:+.1f}, {ch['ci95'][1]:+.1f}]" if ch else "—"
        lines.append(f"| {label} | {row['mad_psi_continuous']:.2f} [{row['mad_psi_ci95'][0]:.2f}, {row['mad_psi_ci95'][1]:.2f}] | {chs} | "
                     f"{100*row['top1']:.1f} % | {100*row['within1']:.1f} % | {row['mape_percent_continuous']:.1f} % | "
                     f"{row['mad_psi_textured']:.2f} / {row['mad_psi_textureless']:.2f} | {row['mad_psi_edge']:.2f} / {row['mad_psi_interior']:.2f} |")
    open(os.path.join(ROOT, "reports", "fcn", "mask_comparison.md"), "w").write("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
