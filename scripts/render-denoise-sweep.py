#!/usr/bin/env python3
"""The render denoiser's settings compared on the same Cycles samples (issue 14, README "Fast and
clean"). Renders 3 scenes of a preset twice (Cycles seeds 1 and 2, raw and light passes kept) and once with
1024 samples and no denoising (the reference), then denoises the two renders again with each
setting below (`phasebench render-denoise`) and measures them (`phasebench render-check`):
seed-to-seed noise, the systematic error both seeds share against the reference (what the filter
smoothed away or added), the total error, and the texture power kept per band. Writes
OUT/results.json and OUT/table.md. Renders are reused when present (`render --resume`).

    scripts/render-denoise-sweep.py [--preset quick] [--work out/render-denoise] [--out reports/render/denoise]
        [--render-args "--samples 48 ..."] [--filter-width 1.5]
(--filter-width renders the seeds and the reference with another pixel filter: the frames before
2026-12-18 used Blender's 1.5 px, reports/render/denoise-filter1.5/.)
Standard library only.
"""
import argparse
import json
import os
import shlex
import subprocess
import sys

PB = os.environ.get("PB", "build/release/apps/phasebench")

# name: render-denoise options. The first is the shipped default (render/postprocess.h).
SETTINGS = [
    ("shipped (11 px, sigma 3 px, guide 0.12, depth weight 20)", []),
    ("19 px, sigma 6, guide 0.12, depth weight 5 (the default until 2026-12-18)",
     ["--diameter", "19", "--sigma-space", "6", "--depth-weight", "5"]),
    ("none (the raw frame)", ["--diameter", "1", "--sigma-space", "0.1"]),
    ("19 px, sigma 6, guide 0.25, depth weight 5", ["--diameter", "19", "--sigma-space", "6", "--sigma-guide", "0.25", "--depth-weight", "5"]),
    ("31 px, sigma 10, guide 0.12, depth weight 5", ["--diameter", "31", "--sigma-space", "10", "--depth-weight", "5"]),
    ("19 px, sigma 6, guide 0.12, depth weight 20", ["--diameter", "19", "--sigma-space", "6"]),
    ("19 px, sigma 6, guide 0.06, depth weight 20", ["--diameter", "19", "--sigma-space", "6", "--sigma-guide", "0.06"]),
    ("11 px, sigma 3, guide 0.12, depth weight 5", ["--depth-weight", "5"]),
    ("11 px, sigma 3, guide 0.06, depth weight 20", ["--sigma-guide", "0.06"]),
    ("7 px, sigma 2, guide 0.12, depth weight 20", ["--diameter", "7", "--sigma-space", "2"]),
    ("15 px, sigma 4, guide 0.08, depth weight 20", ["--diameter", "15", "--sigma-space", "4", "--sigma-guide", "0.08"]),
    ("light paths (--light-passes): indirect and glossy as shipped, direct 7 px / sigma 2", ["LIGHT"]),
    ("light paths: indirect and glossy as shipped, direct unfiltered", ["LIGHT", "--direct-sigma-space", "0"]),
]
REGIONS = ("all", "edges", "textured", "flat")


def run(args, quiet=True):
    cmd = [PB, "--log-level", "warn"] + args
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE if quiet else None, text=True)
    if r.returncode != 0:
        sys.exit("failed (%d): %s\n%s" % (r.returncode, " ".join(map(shlex.quote, cmd)), r.stderr or ""))
    return r.stdout


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--preset", default="quick")
    ap.add_argument("--count", type=int, default=3)
    ap.add_argument("--work", default="out/render-denoise")
    ap.add_argument("--out", default="reports/render/denoise")
    ap.add_argument("--render-args", default="", help="extra render options for the two seeds (e.g. sampling)")
    ap.add_argument("--filter-width", default="", help="render --filter-width for the seeds and the reference (default: the preset's)")
    a = ap.parse_args()
    fw = ["--filter-width", a.filter_width] if a.filter_width else []
    extra = shlex.split(a.render_args) + fw
    for seed in (1, 2):
        run(["render", "--preset", a.preset, "--count", str(a.count), "--out", os.path.join(a.work, "seed%d" % seed),
             "--render-seed", str(seed), "--keep-passes", "--light-passes", "--resume"] + extra)
    run(["render", "--preset", a.preset, "--count", str(a.count), "--out", os.path.join(a.work, "reference"),
         "--samples", "1024", "--no-denoise", "--resume"] + fw)
    scenes = sorted(os.listdir(os.path.join(a.work, "seed1", "items")))[: a.count]
    rows = []
    for k, (name, opts) in enumerate(SETTINGS):
        checks = []
        for scene in scenes:
            outs = []
            for seed in (1, 2):
                o = os.path.join(a.work, "denoised", "s%02d" % k, "seed%d" % seed, scene)
                # The seeds hold light passes: every setting but the light-path one denoises the combined colour.
                mode = [x for x in opts if x != "LIGHT"] if "LIGHT" in opts else ["--combined"] + opts
                run(["render-denoise", "--scene", os.path.join(a.work, "seed%d" % seed, "items", scene), "--out", o] + mode)
                outs.append(o)
            checks.append(json.loads(run(["render-check", "--a", outs[0], "--b", outs[1], "--reference",
                                          os.path.join(a.work, "reference", "items", scene)])))
        mean = lambda region, f: sum(c[region][f] for c in checks) / len(checks)
        row = {"setting": name, "options": opts,
               "noise_dn": {r: mean(r, "noise_dn") for r in REGIONS},
               "systematic_rms_dn": {r: mean(r, "systematic_rms_dn") for r in REGIONS},
               "error_rms_dn": {r: mean(r, "error_rms_dn") for r in REGIONS},
               "texture_power_ratio": [sum(c["texture_power"][b]["texture_power_ratio"] for c in checks) / len(checks) for b in range(3)],
               "per_scene": checks}
        rows.append(row)
        print("%-50s noise %.2f  systematic %.2f  error %.2f  texture %s" % (
            name, row["noise_dn"]["all"], row["systematic_rms_dn"]["all"], row["error_rms_dn"]["all"],
            " ".join("%.2f" % t for t in row["texture_power_ratio"])), flush=True)
    # The choice: least error against the reference among the settings that keep at least 90 % of
    # the texture power in every band (the depth cues live in the texture).
    keep = [r for r in rows if min(r["texture_power_ratio"]) >= 0.9]
    best = min(keep, key=lambda r: r["error_rms_dn"]["all"]) if keep else None
    os.makedirs(a.out, exist_ok=True)
    res = {"protocol": "scripts/render-denoise-sweep.py: %d %s scenes, Cycles seeds 1 and 2 (%s), reference 1024 samples undenoised; "
                       "noise = std(a - b)/sqrt(2), systematic = sqrt(E[(a - ref)(b - ref)]), error = rms(a - ref), DN of the 8-bit scale"
                       % (len(scenes), a.preset, a.render_args or "the preset's sampling"),
           "scenes": scenes, "settings": rows, "chosen": best["setting"] if best else None}
    tmp = os.path.join(a.out, "results.json.tmp")
    json.dump(res, open(tmp, "w"), indent=1)
    os.replace(tmp, os.path.join(a.out, "results.json"))
    lines = ["| setting | noise all / edges / textured / flat (DN) | systematic all / edges / textured | error all (DN) | texture kept (0-1, 1-2, 2-4 px) |",
             "| --- | --- | --- | --- | --- |"]
    for r in rows:
        n, s = r["noise_dn"], r["systematic_rms_dn"]
        mark = "**" if best is r else ""
        lines.append("| %s%s%s | %.2f / %.2f / %.2f / %.2f | %.2f / %.2f / %.2f | %s%.2f%s | %s |" % (
            mark, r["setting"], mark, n["all"], n["edges"], n["textured"], n["flat"], s["all"], s["edges"], s["textured"],
            mark, r["error_rms_dn"]["all"], mark, " / ".join("%.2f" % t for t in r["texture_power_ratio"])))
    lines += ["", res["protocol"] + ". Bold: the least error among the settings that keep >= 90 % of the texture power in every band."]
    tmp = os.path.join(a.out, "table.md.tmp")
    open(tmp, "w").write("\n".join(lines) + "\n")
    os.replace(tmp, os.path.join(a.out, "table.md"))


if __name__ == "__main__":
    main()
