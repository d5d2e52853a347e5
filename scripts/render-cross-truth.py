#!/usr/bin/env python3
"""Point-sampled against 1.5 px-filtered renders, each against both truths (issue 14; README "Render
noise", "Which truth"): the first tauagent scene's two Cycles seeds of each kind checked against both
256-sample undenoised references, and the lighter 7 px / sigma 2 px denoiser applied to the
point-sampled frames' kept passes (noise over the three tauagent scenes, error on scene 0).
Inputs are the work folders of scripts/render-noise-report.sh, one per pixel filter:
    scripts/render-noise-report.sh reports/render/noise/noise.json out/render-noise-pt
    RENDER_ARGS="--filter-width 1.5" scripts/render-noise-report.sh reports/render/noise-filter1.5/noise.json out/render-noise
    scripts/render-cross-truth.py --point out/render-noise-pt --filter1.5 out/render-noise [--out reports/render/noise/cross_truth.json]
Standard library only."""
import argparse, json, os, subprocess, tempfile

PB = os.environ.get("PB", "build/release/apps/phasebench")


def check(a, b, ref=None):
    cmd = [PB, "render-check", "--a", a, "--b", b] + (["--reference", ref] if ref else [])
    return json.loads(subprocess.run(cmd, stdout=subprocess.PIPE, text=True, check=True).stdout)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--point", required=True)
    ap.add_argument("--filter1.5", dest="filter15", required=True)
    ap.add_argument("--out", default="reports/render/noise/cross_truth.json")
    a = ap.parse_args()
    work = {"point": a.point, "filter1.5": a.filter15}
    scene = lambda w, s, i=0: os.path.join(w, "tauagent", s, "items", "tauagent-%04d" % i)
    res = {"protocol": "scripts/render-cross-truth.py: tauagent scene 0 (1024x512, 16 samples, shipped denoiser), Cycles seeds 1 and 2, "
                       "against 256-sample undenoised references rendered with each pixel filter (phasebench render-check); DN of the 8-bit scale",
           "results": []}
    for fk, fw in work.items():
        for rk, rw in work.items():
            res["results"].append({"frames": fk, "reference": rk,
                                   "check": check(scene(fw, "seed1"), scene(fw, "seed2"), scene(rw, "reference"))})
    # The lighter filter on the point-sampled frames' kept passes.
    with tempfile.TemporaryDirectory() as tmp:
        light = []
        for i in range(3):
            outs = []
            for s in ("seed1", "seed2"):
                o = os.path.join(tmp, "%d-%s" % (i, s))
                subprocess.run([PB, "--log-level", "warn", "render-denoise", "--scene", scene(a.point, s, i), "--out", o, "--combined",
                                "--diameter", "7", "--sigma-space", "2"], stdout=subprocess.DEVNULL, check=True)
                outs.append(o)
            light.append(check(*outs, scene(a.point, "reference") if i == 0 else None))
    res["lighter_filter_7px_sigma2_point_sampled"] = {
        "noise_dn_per_scene": [c["all"]["noise_dn"] for c in light],
        "noise_dn_mean": sum(c["all"]["noise_dn"] for c in light) / 3,
        "scene0_vs_reference": light[0]}
    with open(a.out, "w") as f:
        json.dump(res, f, indent=1)
    for r in res["results"]:
        print(r["frames"], "vs", r["reference"], {k: round(r["check"]["all"][k], 2) for k in ("noise_dn", "systematic_rms_dn", "error_rms_dn")})
    print("7 px:", [round(x, 2) for x in res["lighter_filter_7px_sigma2_point_sampled"]["noise_dn_per_scene"]],
          round(light[0]["all"]["error_rms_dn"], 2))


if __name__ == "__main__":
    main()
