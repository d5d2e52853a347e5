#!/usr/bin/env bash
# Does a Gaussian aggregation window (methods' "window_px": each restored patch's centre counts
# more than its border when overlapping patches are averaged) help blind OMP or LISTA? (issue 16;
# README, Sparse methods.) The two natural images rocket and gravel at Psi = 8 under thesis-table2,
# held out from the 6-image K-SVD dictionary of scripts/omp-dictionary-size.sh (trained here if
# missing); LISTA with the shipped thesis-table2 models. Never Kodak. About 3 min on 2 cores.
# Results: reports/sparse-aggregation-window/ (leaderboard.md / .json, results.jsonl).
set -euo pipefail
cd "$(dirname "$0")/.."
PB=${PB:-build/release/apps/phasebench}
W=out/omp-dictionary-size
OUT=${1:-reports/sparse-aggregation-window}
source scripts/natural-heldout2.sh
d="$W/dict-256-192"
train_dictionary 256 192
methods='{"method": "demosaic", "id": "raw"}'
for s in 0 1.5 2 2.5 3 4; do
  win=$([ "$s" = 0 ] && echo "" || echo ", \"window_px\": $s")
  methods="$methods, {\"method\": \"omp\", \"id\": \"omp-w$s\", \"dictionary\": \"$d\"$win}"
done
for t in t4-table2 t8-table2; do
  for s in 0 2 3 4; do
    win=$([ "$s" = 0 ] && echo "" || echo ", \"window_px\": $s")
    methods="$methods, {\"method\": \"lista\", \"id\": \"$t-w$s\", \"model\": \"$t\"$win}"
  done
done
cat > "$W/window-suite.json" <<JSON
{"name": "aggregation-window", "datasets": [{"dir": "$W/heldout2-set", "spec": "$W/heldout2-psi8-table2.json"}], "methods": [$methods]}
JSON
"$PB" --log-level warn bench --suite "$W/window-suite.json" --out "$OUT"
