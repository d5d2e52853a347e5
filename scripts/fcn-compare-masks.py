#!/usr/bin/env python3
"""Learned mask vs the thesis's fixed two-ring mask vs a clear aperture (issue 15 item 3).

Each shipped FCN model (models/fcn/{default,fixed-mask,clear-aperture}) is scored with `fcn evaluate`
on the held-out scenes of its own images set (the same rendered scenes and quarter turns, imaged
through that model's camera; the set named in its training.json). The interval is a paired
percentile bootstrap over held-out *scenes* (a scene's four quarter turns move together; 10000
resamples, seed 1): MAD in Psi of the continuous output, pixel-weighted, and the relative change of
the learned and clear apertures against the fixed mask (the thesis: learned 5-10 % lower).

  scripts/fcn-compare-masks.py [--skip-evaluate]

Writes models/fcn/NAME/validation/ (fcn evaluate) and reports/fcn/mask_comparison.{json,md}.

Any other comparison on one set of held-out scenes: --model LABEL=MODEL_DIR[@IMAGES_DIR][#SHIFTS][+flat]
(repeated; IMAGES_DIR defaults to the set the model was trained with, so an older model can be scored
on a newer set's held-out scenes imaged through its own camera; SHIFTS 2 scores it with `fcn evaluate
--shifts 2`, shift-and-stitch; +flat with `--prior flat`, the training frames' Psi prior divided out), --reference LABEL (default the first), --pair A:B (repeated: B's change against A,
from the same resamples) and --out DIR, which then holds DIR/LABEL/ (fcn evaluate) and DIR/comparison.{json,md}, e.g. the
180-scene retrain (README "FCN depth"):

  scripts/fcn-compare-masks.py --out reports/fcn/compare-180 \
    --model fixed-180=models/fcn/fixed-mask-180 --model learned60-180=models/fcn/learned60-mask-180 \
    --model fixed-60=models/fcn/fixed-mask@out/train/fcn/fixed-mask-180/images-<hash> ..."""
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
    ap.add_argument("--model", action="append", default=[], metavar="LABEL=MODEL_DIR[@IMAGES_DIR]")
    ap.add_argument("--reference", help="the label the others are compared with (default: fixed, or the first --model)")
    ap.add_argument("--out", help="folder for the evaluations and comparison.{json,md} (required with --model)")
    ap.add_argument("--pair", action="append", default=[], metavar="A:B",
                    help="also the paired change of B's MAD against A's (repeated; the same resamples as the reference's column)")
    a = ap.parse_args()
    entries = []  # (label, model dir relative to ROOT, images dir or None, validation dir)
    if a.model:
        if not a.out:
            sys.exit("compare masks: --out is required with --model")
        for m in a.model:
            label, sep, rest = m.partition("=")
            if not sep or not label or not rest:
                sys.exit(f"compare masks: --model {m!r}: expected LABEL=MODEL_DIR[@IMAGES_DIR]")
            rest, _, prior = rest.partition("+")
            if prior not in ("", "flat"):
                sys.exit(f"compare masks: --model {m!r}: the only suffix after + is flat")
            rest, _, shifts = rest.partition("#")
            if shifts not in ("", "1", "2"):
                sys.exit(f"compare masks: --model {m!r}: SHIFTS must be 1 or 2")
            mdir, _, images = rest.partition("@")
            entries.append((label, mdir, images or None, os.path.join(a.out, label), shifts or "1", prior or "training"))
        reference = a.reference or entries[0][0]
    else:
        entries = [(label, os.path.join("models", "fcn", name), None, os.path.join("models", "fcn", name, "validation"), "1", "training")
                   for label, name in MODELS]
        reference = a.reference or "fixed"
    evs, names, model_of, images_of = {}, [], {}, {}
    for label, mrel, images, vrel, shifts, prior in entries:
        mdir = os.path.join(ROOT, mrel)
        if not os.path.exists(os.path.join(mdir, "training.json")):
            if a.model:
                sys.exit(f"compare masks: {mrel} has no training.json")
            print(f"compare masks: {mrel} not trained, skipped")
            continue
        tr = json.load(open(os.path.join(mdir, "training.json")))
        images = images or tr["fcn"]["images_set"]["dir"]
        model_of[label], images_of[label] = mrel, images
        val = os.path.join(ROOT, vrel)
        if not a.skip_evaluate:
            r = subprocess.run([B, "--log-level", "warn", "fcn", "evaluate", "--model", mdir, "--images", os.path.join(ROOT, images),
                                "--split", "test", "--out", val] + (["--shifts", shifts] if shifts != "1" else []) +
                               (["--prior", prior] if prior != "training" else []), cwd=ROOT)
            if r.returncode:
                sys.exit(f"compare masks: fcn evaluate {mrel} failed")
        evs[label] = json.load(open(os.path.join(val, "evaluation.json")))
        names.append(label)
    if reference not in evs:
        sys.exit(f"compare masks: the reference {reference} is missing")
    scenes = {k: per_scene(v) for k, v in evs.items()}
    ids = sorted(scenes[reference])
    for k in names:
        if sorted(scenes[k]) != ids:
            sys.exit(f"compare masks: {k} was validated on other scenes than {reference}")
    rng = random.Random(1)
    mad = {k: [] for k in names}
    rel = {k: [] for k in names if k != reference}
    pairs = []
    for pr in a.pair:
        pa, _, pb = pr.partition(":")
        if pa not in scenes or pb not in scenes or pa == pb:
            sys.exit(f"compare masks: --pair {pr!r}: expected A:B, two different labels of --model")
        pairs.append((pa, pb))
    prel = {pr: [] for pr in pairs}
    full = {k: sum(scenes[k][s][0] for s in ids) / sum(scenes[k][s][1] for s in ids) for k in names}
    for _ in range(a.resamples):
        pick = [rng.choice(ids) for _ in ids]
        m = {k: sum(scenes[k][s][0] for s in pick) / sum(scenes[k][s][1] for s in pick) for k in names}
        for k in names:
            mad[k].append(m[k])
        for k in rel:
            rel[k].append(100 * (m[k] - m[reference]) / m[reference])
        for pa, pb in pairs:
            prel[(pa, pb)].append(100 * (m[pb] - m[pa]) / m[pa])
    command = ("scripts/fcn-compare-masks.py" + "".join(f" --model {m}" for m in a.model) + (f" --reference {a.reference}" if a.reference else "")
               + "".join(f" --pair {pr}" for pr in a.pair) + (f" --out {a.out}" if a.out else ""))
    res = {"command": command, "held_out_scenes": len(ids),
           "items": len(evs[reference]["items"]), "bootstrap": {"over": "held-out scenes", "resamples": a.resamples, "seed": 1},
           "models": {}}
    if a.model:
        res["reference"] = reference
    change_key = f"change_vs_{reference}_percent"
    for label in names:
        e = evs[label]
        row = {"model": model_of[label], "mad_psi_continuous": full[label],
               "mad_psi_ci95": [pct(mad[label], 0.025), pct(mad[label], 0.975)],
               "mad_psi_discrete": e["mad_psi_discrete"], "top1": e["top1"], "within1": e["within1"],
               "mape_percent_continuous": e.get("mape_percent_continuous"), "mad_psi_textured": e["mad_psi_textured"],
               "mad_psi_textureless": e["mad_psi_textureless"], "mad_psi_edge": e["mad_psi_edge"],
               "mad_psi_interior": e["mad_psi_interior"],
               # the classifier's population (textured, away from depth edges): compare with its patch top-1
               "top1_interior_textured": e.get("top1_interior_textured"), "within1_interior_textured": e.get("within1_interior_textured"),
               "interior_textured_fraction": e.get("interior_textured_pixels", 0) / e["pixels"],
               # the same, only pixels whose true Psi is within 0.1 of a class centre (the classifier's exact-Psi condition)
               "top1_class_centre": e.get("top1_class_centre"), "within1_class_centre": e.get("within1_class_centre"),
               "class_centre_fraction": e.get("class_centre_pixels", 0) / e["pixels"],
               "top1_class_centre_interior_textured": e.get("top1_class_centre_interior_textured"),
               "within1_class_centre_interior_textured": e.get("within1_class_centre_interior_textured"),
               "class_centre_interior_textured_fraction": e.get("class_centre_interior_textured_pixels", 0) / e["pixels"]}
        if a.model:
            row["images"] = images_of[label]
        if label in rel:
            row[change_key] = {"mean": 100 * (full[label] - full[reference]) / full[reference],
                                              "ci95": [pct(rel[label], 0.025), pct(rel[label], 0.975)]}
        res["models"][label] = row
    if pairs:
        res["pairs"] = [{"a": pa, "b": pb, "change_percent": {"mean": 100 * (full[pb] - full[pa]) / full[pa],
                                                             "ci95": [pct(prel[(pa, pb)], 0.025), pct(prel[(pa, pb)], 0.975)]}}
                        for pa, pb in pairs]
    out_dir = os.path.join(ROOT, a.out) if a.out else os.path.join(ROOT, "reports", "fcn")
    stem = "comparison" if a.out else "mask_comparison"
    os.makedirs(out_dir, exist_ok=True)
    title = "several models on the same held-out scenes" if a.model else "learned vs fixed mask vs clear aperture"
    lines = [f"# FCN: {title} ({len(ids)} held-out scenes, {res['items']} frames)", "",
             f"`{command}`; 95 % intervals: paired bootstrap over held-out scenes" + (f"; reference: {reference}." if a.model else "."), "",
             f"| {'model' if a.model else 'aperture'} | MAD Ψ (continuous) [95 %] | change vs {reference} [95 %] | top-1 | ±1 | MAPE | MAD textured / textureless | MAD edge / interior | top-1 / ±1, textured interior (share of pixels) | top-1 / ±1 at class-centre Ψ (±0.1): all / textured interior (shares) |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for label, row in res["models"].items():
        ch = row.get(change_key)
        chs = f"{ch['mean']:+.1f} % [{ch['ci95'][0]:+.1f}, {ch['ci95'][1]:+.1f}]" if ch else "—"
        lines.append(f"| {label} | {row['mad_psi_continuous']:.2f} [{row['mad_psi_ci95'][0]:.2f}, {row['mad_psi_ci95'][1]:.2f}] | {chs} | "
                     f"{100*row['top1']:.1f} % | {100*row['within1']:.1f} % | {row['mape_percent_continuous']:.1f} % | "
                     f"{row['mad_psi_textured']:.2f} / {row['mad_psi_textureless']:.2f} | {row['mad_psi_edge']:.2f} / {row['mad_psi_interior']:.2f} | "
                     + (f"{100*row['top1_interior_textured']:.1f} % / {100*row['within1_interior_textured']:.1f} % ({100*row['interior_textured_fraction']:.0f} %) |"
                        if row["top1_interior_textured"] is not None else "– |")
                     + (f" {100*row['top1_class_centre']:.1f} % / {100*row['within1_class_centre']:.1f} % ({100*row['class_centre_fraction']:.0f} %); "
                        f"{100*row['top1_class_centre_interior_textured']:.1f} % / {100*row['within1_class_centre_interior_textured']:.1f} % "
                        f"({100*row['class_centre_interior_textured_fraction']:.0f} %) |"
                        if row["top1_class_centre"] is not None else " – |"))
    if a.model:
        lines += ["", "| model | folder | scored on (its own camera) |", "| --- | --- | --- |"]
        lines += [f"| {k} | `{model_of[k]}` | `{images_of[k]}` |" for k in names]
    if pairs:
        lines += ["", "| pair (B against A) | change of B's MAD Ψ [95 %] |", "| --- | --- |"]
        lines += [f"| {p['b']} against {p['a']} | {p['change_percent']['mean']:+.1f} % [{p['change_percent']['ci95'][0]:+.1f}, "
                  f"{p['change_percent']['ci95'][1]:+.1f}] |" for p in res["pairs"]]
    open(os.path.join(out_dir, stem + ".json"), "w").write(json.dumps(res, indent=1) + "\n")
    open(os.path.join(out_dir, stem + ".md"), "w").write("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
