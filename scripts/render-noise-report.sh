#!/usr/bin/env bash
# Render noise, bias and texture kept by the denoiser, the issue-14 protocol: (1) the first 3 scenes
# of a rendered tauagent set against the same specs rendered with another Cycles seed (noise at the
# production size); (2) 3 quick scenes at the preset's samples, twice (seeds 1, 2), against a
# 1024-sample reference of the same specs (noise, bias, texture power per band). Each result is
# `phasebench render-check` JSON (render/postprocess.h: compare_renders); all go into one file.
#   scripts/render-noise-report.sh TAUAGENT_SET_DIR OUT.json [WORK_DIR]
set -euo pipefail
set_dir=$1
out=$2
work=${3:-out/render-noise}
PB=${PB:-build/release/apps/phasebench}
mkdir -p "$work"
rm -rf "$work/tb" "$work/f1" "$work/f2" "$work/fref"
$PB --log-level warn render --preset tauagent --count 3 --out "$work/tb" --render-seed 2 > /dev/null
for i in 0 1 2; do
  $PB render-check --a "$set_dir/items/tauagent-000$i" --b "$work/tb/items/tauagent-000$i" > "$work/tauagent-$i.json"
done
$PB --log-level warn render --preset quick --count 3 --out "$work/f1" --render-seed 1 > /dev/null
$PB --log-level warn render --preset quick --count 3 --out "$work/f2" --render-seed 2 > /dev/null
$PB --log-level warn render --preset quick --count 3 --out "$work/fref" --samples 1024 > /dev/null
for i in 0 1 2; do
  $PB render-check --a "$work/f1/items/quick-000$i" --b "$work/f2/items/quick-000$i" --reference "$work/fref/items/quick-000$i" \
    > "$work/quick-$i.json"
done
python3 - "$work" "$out" <<'PY'
import json, os, sys
work, out = sys.argv[1], sys.argv[2]
res = {"protocol": "scripts/render-noise-report.sh: noise = std(a - b)/sqrt(2) in DN of the 8-bit scale, b exposed as a",
       "tauagent_vs_second_seed": [json.load(open(os.path.join(work, f"tauagent-{i}.json"))) for i in range(3)],
       "quick_vs_second_seed_and_1024_sample_reference": [json.load(open(os.path.join(work, f"quick-{i}.json"))) for i in range(3)]}
for k in ("tauagent_vs_second_seed", "quick_vs_second_seed_and_1024_sample_reference"):
    rows = res[k]
    res[k + "_mean"] = {region: sum(r[region]["noise_dn"] for r in rows) / len(rows) for region in ("all", "edges", "textured", "flat")}
q = res["quick_vs_second_seed_and_1024_sample_reference"]
res["bias_dn_mean"] = sum(r["all"]["bias_dn"] for r in q) / len(q)
res["texture_power_ratio_mean"] = [sum(r["texture_power"][b]["texture_power_ratio"] for r in q) / len(q) for b in range(3)]
tmp = out + ".tmp"
json.dump(res, open(tmp, "w"), indent=1)
os.replace(tmp, out)
print(json.dumps({k: v for k, v in res.items() if k.endswith("mean")}, indent=1))
PY
