#!/usr/bin/env bash
# Trains the shipped LISTA models (models/lista/*) from configs/lista/*.json: uniform Psi = 8
# (Table 2 conditions) and blind Psi in [0, 8], T = 4 and T = 8, and T = 4 with the FPGA's 4:2:2 YCbCr output. Builds the natural-image training
# sets first (../shared/data/natural only: every Kodak image stays held out). Resumable: rerun after
# a kill and each model continues from its last finished epoch (out/train/*.checkpoint.pt).
# By default the five thesis-kowa models; name t4-table2 t8-table2 for the thesis-table2 ones, which
# also train on the 60 fcn-preset renders (run `phasebench render --preset fcn --count 60 --out
# out/render-fcn` first); t4-psi8-values-renders t8-psi8-values-renders for the Table-2 condition's
# models (thesis-kowa in value space: the natural images' values and the same 60 renders' 8-bit sRGB values);
# t4-blind-values t8-blind-values for the value-space blind models (Psi 0...8, natural images' values).
# t8-psi8-values-renders starts from the trained t4-psi8-values-renders ("init_from"): name the T = 4 first.
set -euo pipefail
cd "$(dirname "$0")/.."
PB=${PB:-build/release/apps/phasebench}
for name in ${*:-t4-psi8 t8-psi8 t4-blind t8-blind t4-psi8-ycbcr}; do
  echo "== LISTA $name"
  "$PB" --seed 1 train lista --spec "configs/lista/$name.json" --out "models/lista/$name" --work out/train
done
