#!/usr/bin/env bash
# Does a larger sparse dictionary help blind OMP? (issue 16; README, Sparse methods.) Trains K-SVD
# dictionaries of 256 -> 192 (the shipped recipe), 256 -> 256, 512 -> 384 and 512 -> 512 atoms on six of
# the eight natural images and scores blind OMP on the other two (rocket, gravel) at Psi = 8 under
# thesis-table2. Never Kodak. About 5 min on 2 cores. Results: out/omp-dictionary-size/bench/.
set -euo pipefail
cd "$(dirname "$0")/.."
PB=${PB:-build/release/apps/phasebench}
W=out/omp-dictionary-size
mkdir -p "$W/train6" "$W/heldout2"
for f in ../shared/data/natural/*; do
  case "$(basename "$f")" in
    rocket.*|gravel.*) cp -f "$f" "$W/heldout2/" ;;
    *.png|*.jpg) cp -f "$f" "$W/train6/" ;;
  esac
done
cat > "$W/heldout2-psi8-table2.json" <<JSON
{"kind": "uniform", "name": "natural-heldout2-psi8-table2", "camera": "thesis-table2", "sources": ["$W/heldout2"], "psi": [8], "train_fraction": 0, "seed": 11}
JSON
methods='[{"method": "demosaic", "id": "raw"}'
for cfg in "256 192" "256 256" "512 384" "512 512"; do
  set -- $cfg
  d="$W/dict-$1-$2"
  [ -f "$d/dictionary.json" ] || "$PB" --seed 1 --log-level warn sparse train --out "$d" --images "$W/train6" --samples 100000 \
    --trained-atoms "$1" --atoms "$2" --iterations 20 --sparsity 6
  methods="$methods, {\"method\": \"omp\", \"id\": \"omp-$1-$2\", \"dictionary\": \"$d\"}"
done
cat > "$W/suite.json" <<JSON
{"name": "omp-dictionary-size", "datasets": [{"dir": "$W/heldout2-set", "spec": "$W/heldout2-psi8-table2.json"}], "methods": $methods]}
JSON
"$PB" --log-level warn bench --suite "$W/suite.json" --out "$W/bench"
