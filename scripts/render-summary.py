#!/usr/bin/env python3
"""Summary of a rendered set for reports/: per scene the family, render time (build / RGB / depth),
samples, the Psi coverage for the camera (occupied 0.1-bins, lowest and highest occupied Psi,
clamped and background fractions), as notes.json, a Markdown table and the Psi histogram of all
scenes together (gnuplot SVG). Standard library only.

    scripts/render-summary.py RENDER_DIR OUT_DIR [COMMAND]
"""
import json
import os
import subprocess
import sys


def main():
    src, out = sys.argv[1], sys.argv[2]
    command = sys.argv[3] if len(sys.argv) > 3 else ""
    os.makedirs(out, exist_ok=True)
    scenes, total_hist = [], {}
    for name in sorted(os.listdir(os.path.join(src, "items"))):
        path = os.path.join(src, "items", name, "meta.json")
        if not os.path.exists(path):
            continue
        m = json.load(open(path))
        psi = m["psi"]
        hist = [h for h in psi["histogram"] if h["pixels"] > 0]
        pixels = m["spec"]["width"] * m["spec"]["height"]
        for h in hist:
            total_hist[h["psi"]] = total_hist.get(h["psi"], 0) + h["pixels"]
        sec = m["scene"]["seconds"]
        scenes.append({
            "scene": name, "family": m["spec"]["family"], "samples": m["spec"].get("samples"),
            "threads": m["spec"].get("threads"),
            "seconds": {"build": sec["build"], "render_rgb": sec["render_rgb"], "render_depth": sec["render_depth"],
                        "total_with_io": m["render_seconds_total"]},
            "occupied_psi_bins": psi["occupied_bins"],
            "psi_min": min(h["psi"] for h in hist), "psi_max": max(h["psi"] for h in hist),
            "clamped_fraction": psi["clamped_fraction"], "background_fraction": psi["background_pixels"] / pixels,
            "layout": m["scene"].get("layout"), "post": m.get("post", {}),
            "scene_scale": m["scene"].get("camera", {}).get("scene_scale"),
            "psi_histogram": hist})
    if not scenes:
        sys.exit("render-summary: no finished scenes in " + src)
    tot = [s["seconds"]["total_with_io"] for s in scenes]
    rgb = [s["seconds"]["render_rgb"] for s in scenes]
    summary = {"scenes": len(scenes), "seconds_total_mean": sum(tot) / len(tot), "seconds_total_min": min(tot),
               "seconds_total_max": max(tot), "seconds_rgb_mean": sum(rgb) / len(rgb),
               "seconds_build_mean": sum(s["seconds"]["build"] for s in scenes) / len(scenes),
               "seconds_depth_mean": sum(s["seconds"]["render_depth"] for s in scenes) / len(scenes),
               "seconds_total_median": sorted(tot)[len(tot) // 2],
               "reach_both_ends": sum(1 for s in scenes if s["psi_min"] <= -3.9 and s["psi_max"] >= 9.9),
               "families": {f: sum(1 for s in scenes if s["family"] == f) for f in sorted({s["family"] for s in scenes})}}
    # A set resumed with another --threads holds frames timed at both: their times are not comparable.
    by_threads = {}
    for s in scenes:
        by_threads.setdefault(str(s["threads"]), []).append(s["seconds"]["total_with_io"])
    summary["seconds_total_by_threads"] = {k: {"scenes": len(v), "mean": sum(v) / len(v), "median": sorted(v)[len(v) // 2]}
                                           for k, v in sorted(by_threads.items())}
    posts = [s["post"] for s in scenes if "textureless_fraction" in s["post"]]
    if posts:  # the issue-14 measures: texture a blur can be read from, exposure
        for k in ("textureless_fraction", "clipped_fraction", "black_fraction"):
            v = [p[k] for p in posts]
            summary[k + "_mean"], summary[k + "_max"] = sum(v) / len(v), max(v)
        summary["seconds_post_mean"] = sum(p.get("seconds", 0) for p in posts) / len(posts)
        summary["occupied_psi_bins_mean"] = sum(s["occupied_psi_bins"] for s in scenes) / len(scenes)
    notes = {"command": command, "machine": os.environ.get("PHASEBENCH_MACHINE", "2-core VM (Debian 12)"), "summary": summary, "scenes": scenes}
    with open(os.path.join(out, "notes.json.tmp"), "w") as f:
        json.dump(notes, f, indent=1)
    os.replace(os.path.join(out, "notes.json.tmp"), os.path.join(out, "notes.json"))
    lines = ["| scene | family | layout | samples | threads | build s | RGB s | depth s | total s | Psi bins | Psi min..max | clamped % | "
             "background % | textureless % | clipped % | black % |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for s in scenes:
        t = s["seconds"]
        lines.append(f"| {s['scene']} | {s['family']} | {s['layout']} | {s['samples']} | {s['threads']} | {t['build']:.1f} | {t['render_rgb']:.1f} | "
                     f"{t['render_depth']:.1f} | {t['total_with_io']:.1f} | {s['occupied_psi_bins']} | "
                     f"{s['psi_min']:.1f}..{s['psi_max']:.1f} | {100 * s['clamped_fraction']:.1f} | "
                     f"{100 * s['background_fraction']:.1f} | {100 * s['post'].get('textureless_fraction', float('nan')):.1f} | "
                     f"{100 * s['post'].get('clipped_fraction', float('nan')):.2f} | {100 * s['post'].get('black_fraction', float('nan')):.2f} |")
    with open(os.path.join(out, "scenes.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    dat = os.path.join(out, "psi_histogram.dat")
    with open(dat, "w") as f:
        all_px = sum(total_hist.values())
        for p in sorted(total_hist):
            f.write(f"{p} {total_hist[p] / all_px}\n")
    svg = os.path.join(out, "psi_histogram.svg")
    gp = (f"set terminal svg size 800,400; set output '{svg}'; set title 'Psi histogram, {len(scenes)} scenes together "
          f"(0.1 bins; the end bins hold the clamped pixels)'; set xlabel 'Psi'; set ylabel 'fraction of pixels'; "
          f"set logscale y; set style fill solid; plot '{dat}' using 1:2 with boxes notitle")
    subprocess.run(["gnuplot", "-e", gp], check=True)
    os.remove(dat)
    print(json.dumps(summary, indent=1))


if __name__ == "__main__":
    main()
