#!/usr/bin/env bash
# Does a larger patch help blind OMP? (issue 16; README, Sparse methods, "Larger patches".) Chooses the
# patch side, the dictionary size, the atom limit and the error target's gain on images OMP never saw,
# before they are scored on Kodak: K-SVD dictionaries in value space (--photo-encoding values) on six
# of the eight natural images, blind OMP with the predicted DC and two DC back-projection steps on the
# other two (rocket, gravel) at Psi = 6 and 8 through thesis-kowa in value space (the Table-2 condition);
# then the same in linear light (dictionaries trained in light, the pair through thesis-table2, sRGB scores).
# Never Kodak. About 15 min on 2 cores. Results: ${1:-reports/sparse-patch-size}/ (leaderboard, results.jsonl)
# and its light/.
set -euo pipefail
cd "$(dirname "$0")/.."
PB=${PB:-build/release/apps/phasebench}
W=out/omp-patch-size
OUT=${1:-reports/sparse-patch-size}
source scripts/natural-heldout2.sh  # the 6 / 2 split into $W/train6, $W/heldout2; $W/heldout2-values.json
# K-SVD on the six training images, PATCH-px patches, TRAINED atoms learnt, KEPT kept: $W/dict-pPATCH-TRAINED-KEPT.
# LIGHT=1: trained in linear light instead, in $W/lin-dict-pPATCH-TRAINED-KEPT.
train() {
  local d="$W/dict-p$1-$2-$3" enc="--photo-encoding values"
  [ "${LIGHT:-0}" = 1 ] && d="$W/lin-dict-p$1-$2-$3" && enc=""
  [ -f "$d/dictionary.json" ] || "$PB" --seed 1 --log-level warn sparse train --out "$d" --images "$W/train6" --samples 100000 \
    --trained-atoms "$2" --atoms "$3" --iterations 20 --sparsity 6 $enc --patch "$1" > /dev/null
}
omp() {  # id dictionary-folder-in-$W extra-json (STEPS, VOTE: the DC steps and the vote's radius, default 2, 32)
  methods="$methods, {\"method\": \"omp\", \"id\": \"$1\", \"dictionary\": \"$W/$2\", \"dc\": \"predicted\", \"dc_iterations\": ${STEPS:-2}, \"dc_vote_px\": ${VOTE:-32}$3}"
}
methods='{"method": "demosaic", "id": "raw"}'
for cfg in "8 256 192" "10 256 192" "12 384 288" "12 512 384" "14 512 384"; do
  set -- $cfg
  train "$@"
  omp "p$1-$2-$3" "dict-p$1-$2-$3" ""
done
for atoms in 8 16 24; do
  for gain in 0.8 1.0 1.15; do
    [ "$atoms-$gain" = "8-1.15" ] || omp "p12-512-384-atoms$atoms-gain$gain" "dict-p12-512-384" ", \"max_atoms\": $atoms, \"error_gain\": $gain"
  done
done
omp "p8-256-192-atoms16-gain1.0" "dict-p8-256-192" ", \"max_atoms\": 16, \"error_gain\": 1.0"
omp "p10-256-192-atoms16-gain1.0" "dict-p10-256-192" ", \"max_atoms\": 16, \"error_gain\": 1.0"
# On top of the chosen 12-px setting: an aggregation window, a third DC step, a wider Psi vote.
P12=', "max_atoms": 16, "error_gain": 1.0'
for w in 2 3 4 6; do omp "p12-512-384-atoms16-gain1.0-window$w" "dict-p12-512-384" "$P12, \"window_px\": $w"; done
STEPS=3 omp "p12-512-384-atoms16-gain1.0-steps3" "dict-p12-512-384" "$P12"
VOTE=48 omp "p12-512-384-atoms16-gain1.0-vote48" "dict-p12-512-384" "$P12"
cat > "$W/suite.json" <<JSON
{"name": "omp-patch-size", "description": "Blind OMP's patch side, dictionary size, atom limit and error gain, chosen on two natural images held out from the 6-image value-space dictionaries (rocket, gravel; Psi 6 and 8, thesis-kowa in value space, AWGN 3 DN, stride 2), all with the predicted DC and two DC back-projection steps. scripts/omp-patch-size.sh.", "datasets": [{"dir": "$W/heldout2-set", "spec": "$W/heldout2-values.json"}], "methods": [$methods], "timing": {"warmup": 0, "repetitions": 1}, "samples": 0, "seed": 1}
JSON
"$PB" --log-level warn bench --suite "$W/suite.json" --out "$OUT"

# Linear light: the held-out pair through thesis-table2 in light, the dictionaries trained in light.
cat > "$W/heldout2-light.json" <<JSON
{"kind": "uniform", "name": "natural-heldout2-light", "camera": "thesis-table2", "sources": ["$W/heldout2"], "psi": [6, 8], "train_fraction": 0, "seed": 11}
JSON
LIGHT=1 train 8 256 192
LIGHT=1 train 12 512 384
methods='{"method": "demosaic", "id": "raw"}'
omp "p8-256-192" "lin-dict-p8-256-192" ""
omp "p12-512-384" "lin-dict-p12-512-384" ""
for cfg in "16 1.0" "16 1.15" "16 1.4" "8 1.0" "8 1.4"; do
  set -- $cfg
  omp "p12-512-384-atoms$1-gain$2" "lin-dict-p12-512-384" ", \"max_atoms\": $1, \"error_gain\": $2"
done
cat > "$W/suite-light.json" <<JSON
{"name": "omp-patch-size-light", "description": "The same choice in linear light: dictionaries trained in light on the six images, rocket and gravel at Psi 6 and 8 through thesis-table2 (AWGN 3 DN, stride 2, sRGB scores), both DC options. scripts/omp-patch-size.sh.", "datasets": [{"dir": "$W/heldout2-light-set", "spec": "$W/heldout2-light.json"}], "methods": [$methods], "timing": {"warmup": 0, "repetitions": 1}, "samples": 0, "seed": 1}
JSON
"$PB" --log-level warn bench --suite "$W/suite-light.json" --out "$OUT/light"
