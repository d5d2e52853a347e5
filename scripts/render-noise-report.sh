#!/usr/bin/env bash
# Render noise, systematic error and texture kept by the denoiser, the issue-14 protocol:
# (1) 3 tauagent scenes (1024x512) rendered twice, Cycles seeds 1 and 2: noise at the production size;
# (1b) the first tauagent scene against a 256-sample undenoised reference: the total error at the
#     production size;
# (2) 3 quick scenes at the preset's sampling, twice (seeds 1, 2), against a 1024-sample reference
#     of the same specs that is not denoised: noise, bias, the systematic error both seeds share,
#     the total error and the texture power per band (against a denoised reference the filter's own
#     smoothing would cancel out of every measure). Each result is `phasebench render-check` JSON
#     (render/postprocess.h: compare_renders); all go into one file. The seed renders keep their
#     raw passes, so scripts/render-denoise-sweep.py --work WORK/quick can reuse them.
#   scripts/render-noise-report.sh OUT.json [WORK_DIR]      (about 16 min on 2 cores)
# RENDER_ARGS adds render options to every render, e.g. RENDER_ARGS="--filter-width 1.5" for the
# pixel filter of the frames before 2026-12-18 (reports/render/noise-filter1.5/).
set -euo pipefail
out=$1
work=${2:-out/render-noise}
PB=${PB:-build/release/apps/phasebench}
read -r -a extra <<< "${RENDER_ARGS:-}"
mkdir -p "$work"
for s in 1 2; do
  $PB --log-level warn render --preset tauagent --count 3 --out "$work/tauagent/seed$s" --render-seed $s --keep-passes --resume "${extra[@]}" > /dev/null
  $PB --log-level warn render --preset quick --count 3 --out "$work/quick/seed$s" --render-seed $s --keep-passes --resume "${extra[@]}" > /dev/null
done
$PB --log-level warn render --preset tauagent --count 1 --out "$work/tauagent/reference" --samples 256 --no-denoise --resume "${extra[@]}" > /dev/null
$PB render-check --a "$work/tauagent/seed1/items/tauagent-0000" --b "$work/tauagent/seed2/items/tauagent-0000" \
  --reference "$work/tauagent/reference/items/tauagent-0000" > "$work/tauagent-0-reference.json"
$PB --log-level warn render --preset quick --count 3 --out "$work/quick/reference" --samples 1024 --no-denoise --resume "${extra[@]}" > /dev/null
for i in 0 1 2; do
  $PB render-check --a "$work/tauagent/seed1/items/tauagent-000$i" --b "$work/tauagent/seed2/items/tauagent-000$i" > "$work/tauagent-$i.json"
  $PB render-check --a "$work/quick/seed1/items/quick-000$i" --b "$work/quick/seed2/items/quick-000$i" \
    --reference "$work/quick/reference/items/quick-000$i" > "$work/quick-$i.json"
done
python3 - "$work" "$out" <<'PY'
import json, os, sys
work, out = sys.argv[1], sys.argv[2]
res = {"protocol": "scripts/render-noise-report.sh: noise = std(a - b)/sqrt(2), systematic = sqrt(E[(a - ref)(b - ref)]), "
                   "error = rms(a - ref), in DN of the 8-bit scale, b and the reference exposed as a; the reference is not denoised",
       "tauagent_vs_second_seed": [json.load(open(os.path.join(work, f"tauagent-{i}.json"))) for i in range(3)],
       "tauagent0_vs_second_seed_and_256_sample_reference": json.load(open(os.path.join(work, "tauagent-0-reference.json"))),
       "quick_vs_second_seed_and_1024_sample_reference": [json.load(open(os.path.join(work, f"quick-{i}.json"))) for i in range(3)]}
regions = ("all", "edges", "textured", "flat")
for k in ("tauagent_vs_second_seed", "quick_vs_second_seed_and_1024_sample_reference"):
    rows = res[k]
    res[k + "_mean"] = {region: sum(r[region]["noise_dn"] for r in rows) / len(rows) for region in regions}
q = res["quick_vs_second_seed_and_1024_sample_reference"]
res["bias_dn_mean"] = sum(r["all"]["bias_dn"] for r in q) / len(q)
for f in ("systematic_rms_dn", "error_rms_dn"):
    res[f + "_mean"] = {region: sum(r[region][f] for r in q) / len(q) for region in regions}
res["texture_power_ratio_mean"] = [sum(r["texture_power"][b]["texture_power_ratio"] for r in q) / len(q) for b in range(3)]
os.makedirs(os.path.dirname(out) or ".", exist_ok=True)
tmp = out + ".tmp"
json.dump(res, open(tmp, "w"), indent=1)
os.replace(tmp, out)
print(json.dumps({k: v for k, v in res.items() if k.endswith("mean")}, indent=1))
PY
