#!/usr/bin/env bash
# Does the K-SVD training of the 12-px dictionary limit blind OMP? (issue 16, "training data ...
# dictionary size": README, Sparse methods, "Larger patches".) The 12-px recipe of reproduce-sparse's
# -p12 rows (512 atoms learnt, 384 kept, value space) trained on six of the eight natural images with
# more training patches, more K-SVD iterations, another training sparsity, the exact SVD atom update
# or three more photographs from Debian packages, then blind OMP (<= 16 atoms, error gain 1.0,
# predicted DC, two DC back-projection steps) on the held-out pair (rocket, gravel) at Psi = 6 and 8
# through thesis-kowa in value space, the held-out set of scripts/omp-patch-size.sh. Never Kodak.
# About 22 min on 2 cores (the exact update 9 of them).
# Results: ${1:-reports/sparse-dictionary-training}/ (leaderboard, results.jsonl).
set -euo pipefail
cd "$(dirname "$0")/.."
PB=${PB:-build/release/apps/phasebench}
W=out/omp-patch-size
OUT=${1:-reports/sparse-dictionary-training}
source scripts/natural-heldout2.sh  # the 6 / 2 split into $W/train6, $W/heldout2; $W/heldout2-values.json
scripts/debian-photos.sh > /dev/null  # plus3's extra photographs (licences: out/debian-photos/provenance.json)
methods='{"method": "demosaic", "id": "raw"}'
# id samples iterations sparsity extra-flags: $W/p12-train-ID. plus3: the six and the three natural
# photographs two Debian packages ship (scikit-learn's china and flower, matplotlib's grace_hopper).
for cfg in "base 100000 20 6" "samples200k 200000 20 6" "iterations40 100000 40 6" "sparsity4 100000 20 4" \
           "sparsity10 100000 20 10" "exact 100000 20 6 --exact" "plus3 100000 20 6 --images out/debian-photos/images"; do
  set -- $cfg
  d="$W/p12-train-$1"
  [ -f "$d/dictionary.json" ] || { echo "omp-dictionary-training: training $1" >&2;
    "$PB" --seed 1 --log-level warn sparse train --out "$d" --images "$W/train6" --samples "$2" --trained-atoms 512 \
      --atoms 384 --iterations "$3" --sparsity "$4" --photo-encoding values --patch 12 "${@:5}" > /dev/null; }
  methods="$methods, {\"method\": \"omp\", \"id\": \"p12-$1\", \"dictionary\": \"$d\", \"dc\": \"predicted\", \"dc_iterations\": 2, \"dc_vote_px\": 32, \"max_atoms\": 16, \"error_gain\": 1.0}"
done
cat > "$W/suite-training.json" <<JSON
{"name": "omp-dictionary-training", "description": "The 12-px value-space dictionary's K-SVD training (patches, iterations, sparsity, exact update) and training photographs (plus3: three from Debian packages), chosen on two natural images held out from the 6-image dictionaries (rocket, gravel; Psi 6 and 8, thesis-kowa in value space, AWGN 3 DN, stride 2), blind OMP with <= 16 atoms, error gain 1.0, the predicted DC and two DC back-projection steps. scripts/omp-dictionary-training.sh.", "datasets": [{"dir": "$W/heldout2-set", "spec": "$W/heldout2-values.json"}], "methods": [$methods], "timing": {"warmup": 0, "repetitions": 1}, "samples": 0, "seed": 1}
JSON
"$PB" --log-level warn bench --suite "$W/suite-training.json" --out "$OUT"
