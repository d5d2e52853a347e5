#!/usr/bin/env python3
"""The FCN classifier's learning curve (issue 15 item 2): held-out error against training patches.

Trains the fixed-mask Psi classifier (configs/fcn/fixed-mask.json, stage 1 only) on evenly spaced
subsets of the training contexts of configs/datasets/patches-fcn.json (`classifier.max_contexts`),
the same epochs each, and scores each on the whole test split (the held-out natural images and
rendered scenes, every context at all 15 classes, imaged in the graph with fresh AWGN 3 DN). The
full-size point is the shipped fixed-mask model's own stage 1 (models/fcn/fixed-mask/training.json).

  scripts/fcn-learning-curve.py [--sizes 306,612,1224]

Writes reports/fcn/learning_curve.{json,svg}. Runs go to out/train/fcn-curve/curve-N (resumable).
Another recipe and its trained model: --spec configs/fcn/S.json --model models/fcn/M --out DIR (runs
then go to out/train/fcn-curve/S/curve-N), e.g. the 180-scene set:

  scripts/fcn-learning-curve.py --spec configs/fcn/fixed-mask-180.json --model models/fcn/fixed-mask-180 \
    --sizes 846,1692,3384 --out reports/fcn/learning-curve-180"""
import argparse, ast, hashlib, json, math, os, subprocess, sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
B = os.path.join(ROOT, "build", "release", "apps", "phasebench")


def npy_rows(path):
    with open(path, "rb") as f:
        head = f.read(10)
        hlen = int.from_bytes(head[8:10], "little") if head[6] == 1 else int.from_bytes(head[8:10] + f.read(2), "little")
        return ast.literal_eval(f.read(hlen).decode("latin1"))["shape"][0]


def point(training, contexts, source):
    c = training["classifier"]
    g = c["test_in_graph"]
    return {"train_contexts": contexts, "train_patches_per_epoch": contexts * 15, "steps": c["steps"],
            "test_patches": g["count"], "top1": g["top1"], "within1": g["within1"], "source": source}


def svg(points, path):
    W, H, L, R, T, Bm = 560, 360, 60, 20, 30, 50
    xs = [math.log2(p["train_contexts"]) for p in points]
    x0, x1 = min(xs) - 0.3, max(xs) + 0.3
    px = lambda x: L + (x - x0) / (x1 - x0) * (W - L - R)
    py = lambda y: T + (1 - y) * (H - T - Bm)
    o = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" font-family="sans-serif" font-size="12">',
         f'<rect width="{W}" height="{H}" fill="white"/>',
         f'<text x="{W/2}" y="18" text-anchor="middle">Psi classifier (fixed mask): held-out accuracy against training contexts</text>',
         f'<line x1="{L}" y1="{H-Bm}" x2="{W-R}" y2="{H-Bm}" stroke="black"/><line x1="{L}" y1="{T}" x2="{L}" y2="{H-Bm}" stroke="black"/>',
         f'<text x="{(L+W-R)/2}" y="{H-12}" text-anchor="middle">training contexts (x 15 classes per epoch), log scale</text>',
         f'<text x="16" y="{(T+H-Bm)/2}" transform="rotate(-90 16 {(T+H-Bm)/2})" text-anchor="middle">held-out accuracy</text>']
    for y in [0.2, 0.4, 0.6, 0.8, 1.0]:
        o.append(f'<text x="{L-6}" y="{py(y)+4:.1f}" text-anchor="end">{y:.1f}</text>')
        o.append(f'<line x1="{L}" y1="{py(y):.1f}" x2="{W-R}" y2="{py(y):.1f}" stroke="#ddd"/>')
    for p, x in zip(points, xs):
        o.append(f'<text x="{px(x):.1f}" y="{H-Bm+16}" text-anchor="middle">{p["train_contexts"]}</text>')
    for key, c, label in [("top1", "#1f77b4", "top-1"), ("within1", "#d62728", "within +-1 class")]:
        o.append('<polyline fill="none" stroke="%s" stroke-width="2" points="%s"/>' %
                 (c, " ".join(f"{px(x):.1f},{py(p[key]):.1f}" for p, x in zip(points, xs))))
        for p, x in zip(points, xs):
            o.append(f'<circle cx="{px(x):.1f}" cy="{py(p[key]):.1f}" r="3" fill="{c}"/>')
        o.append(f'<text x="{px(xs[-1]) - 8:.1f}" y="{py(points[-1][key]) + 16:.1f}" text-anchor="end" fill="{c}">{label}</text>')
    o.append("</svg>")
    open(path, "w").write("\n".join(o) + "\n")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", default="306,612,1224")
    ap.add_argument("--out", default="reports/fcn")
    ap.add_argument("--spec", default="configs/fcn/fixed-mask.json", help="the recipe (its stage 1 is rerun on subsets)")
    ap.add_argument("--model", default="models/fcn/fixed-mask", help="the model trained by --spec on all contexts")
    a = ap.parse_args()
    default = a.spec == "configs/fcn/fixed-mask.json"
    base = json.load(open(os.path.join(ROOT, a.spec)))
    full = json.load(open(os.path.join(ROOT, a.model, "training.json")))
    if full["spec"]["name"] != base["name"]:
        sys.exit(f"learning curve: {a.model} was trained by the spec named {full['spec']['name']}, not {a.spec}")
    pdir = os.path.join(ROOT, full["patches_set"]["dir"])
    if hashlib.sha256(open(os.path.join(pdir, "manifest.json"), "rb").read()).hexdigest() != full["patches_set"]["manifest_sha256"]:
        sys.exit(f"learning curve: the local patches set is not the one {a.model} was trained on; rebuild it first")
    points = []
    runs = os.path.join("out", "train", "fcn-curve") if default else os.path.join("out", "train", "fcn-curve", base["name"])
    os.makedirs(os.path.join(ROOT, runs), exist_ok=True)
    for n in [int(v) for v in a.sizes.split(",")]:
        # The trainer's work folder is out/train/fcn/<name>: each recipe's points get their own, so one
        # recipe's curve does not overwrite another's resumable checkpoints.
        spec = dict(base, name=f"{base['name']}-curve-{n}", fcn_stages=False)
        spec.pop("images_spec", None)
        spec["classifier"] = dict(base["classifier"], max_contexts=n)
        sp = os.path.join(ROOT, runs, f"curve-{n}.json")
        json.dump(spec, open(sp, "w"), indent=1)
        out = os.path.join(ROOT, runs, f"curve-{n}")
        if not os.path.exists(os.path.join(out, "training.json")):
            print(f"learning curve: {n} contexts ...", flush=True)
            r = subprocess.run([B, "--log-level", "warn", "train", "fcn", "--spec", sp, "--out", out], cwd=ROOT)
            if r.returncode:
                sys.exit(f"learning curve: training on {n} contexts failed")
        points.append(point(json.load(open(os.path.join(out, "training.json"))), n, os.path.join(runs, f"curve-{n}")))
    n_full = npy_rows(os.path.join(pdir, "patches", "train_context.npy"))
    points.append(point(full, n_full, a.model + " (stage 1)"))
    points.sort(key=lambda p: p["train_contexts"])
    os.makedirs(os.path.join(ROOT, a.out), exist_ok=True)
    command = "scripts/fcn-learning-curve.py --sizes " + a.sizes
    if not default:
        command += f" --spec {a.spec} --model {a.model} --out {a.out}"
    res = {"command": command, "spec": a.spec,
           "patches_set": full["patches_set"], "epochs": base["classifier"]["epochs"], "points": points,
           "note": "same epochs for every size, so the smaller sets also take fewer steps"}
    open(os.path.join(ROOT, a.out, "learning_curve.json"), "w").write(json.dumps(res, indent=1) + "\n")
    svg(points, os.path.join(ROOT, a.out, "learning_curve.svg"))
    for p in points:
        print(f'{p["train_contexts"]:6d} contexts: top-1 {p["top1"]:.3f}, +-1 {p["within1"]:.3f} ({p["steps"]} steps)')


if __name__ == "__main__":
    main()
