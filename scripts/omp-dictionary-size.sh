#!/usr/bin/env bash
# Does a larger sparse dictionary help blind OMP? (issue 16; README, Sparse methods.) Trains K-SVD
# dictionaries of 256 -> 192 (the shipped recipe), 256 -> 256, 512 -> 384 and 512 -> 512 atoms on six of
# the eight natural images and scores blind OMP on the other two (rocket, gravel) at Psi = 8 under
# thesis-table2. Never Kodak. About 5 min on 2 cores. Results: out/omp-dictionary-size/bench/.
set -euo pipefail
cd "$(dirname "$0")/.."
PB=${PB:-build/release/apps/phasebench}
W=out/omp-dictionary-size
source scripts/natural-heldout2.sh
methods='[{"method": "demosaic", "id": "raw"}'
for cfg in "256 192" "256 256" "512 384" "512 512"; do
  set -- $cfg
  d="$W/dict-$1-$2"
  train_dictionary "$1" "$2"
  methods="$methods, {\"method\": \"omp\", \"id\": \"omp-$1-$2\", \"dictionary\": \"$d\"}"
done
cat > "$W/suite.json" <<JSON
{"name": "omp-dictionary-size", "datasets": [{"dir": "$W/heldout2-set", "spec": "$W/heldout2-psi8-table2.json"}], "methods": $methods]}
JSON
"$PB" --log-level warn bench --suite "$W/suite.json" --out "$W/bench"
