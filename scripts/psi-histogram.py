#!/usr/bin/env python3
"""Share of pixels at each integer Psi in one split of an images set, summed from the per-item
Psi histograms the dataset builder writes (items/*/meta.json "psi.histogram"; no image is read).

  scripts/psi-histogram.py out/train/fcn/fixed-mask-180/images-95a911510782 [--split train]

Prints one line per integer Psi (bins rounded to the nearest integer) and the item count."""
import argparse, collections, json, os, sys


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("set", help="an images set folder (holds manifest.json and items/)")
    ap.add_argument("--split", default="train")
    a = ap.parse_args()
    manifest = json.load(open(os.path.join(a.set, "manifest.json")))
    if a.split not in manifest["splits"]:
        sys.exit(f"psi histogram: {a.set} has no split {a.split!r} (it has {', '.join(manifest['splits'])})")
    counts, total, items = collections.Counter(), 0, 0
    for item in manifest["splits"][a.split]:
        meta = json.load(open(os.path.join(a.set, "items", item, "meta.json")))
        for b in meta["psi"]["histogram"]:
            counts[round(b["psi"])] += b["pixels"]
            total += b["pixels"]
        items += 1
    if not total:
        sys.exit(f"psi histogram: split {a.split!r} of {a.set} has no pixels")
    print(f"{items} items, {total} pixels ({a.split})")
    for psi in sorted(counts):
        print(f"Psi {psi:3d}: {100 * counts[psi] / total:5.1f} %")


if __name__ == "__main__":
    main()
