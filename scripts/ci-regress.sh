#!/usr/bin/env bash
# Deterministic performance regression check for CI (README "CI regression tracking"): counts the
# instructions of the hot-path kernels under valgrind's callgrind and compares them with the
# committed baseline; exit 1 when one grew by more than 5 %. OpenBLAS is pinned to its SSE3 kernels
# so the count does not depend on which x86-64 CPU the CI machine has.
#   scripts/ci-regress.sh           check (writes out/ci/regress.md and appends out/ci/history.jsonl)
#   scripts/ci-regress.sh --update  measure and make the result the new baseline (commit it)
set -euo pipefail
cd "$(dirname "$0")/.."
PB=build/release/apps/phasebench
K=build/release/benchmark/instr_kernels
BASE=reports/ci/instructions-baseline.json
OUT=out/ci
mkdir -p "$OUT"
rm -f "$OUT/instructions.json"
for w in omp psf ssim lista imaging grouped lowrank; do
  OPENBLAS_CORETYPE=Prescott "$PB" --log-level warn instructions --name "$w" --out "$OUT/instructions.json" -- "$K" "$w" > /dev/null
done
if [ "${1:-}" = "--update" ]; then
  mkdir -p "$(dirname "$BASE")"
  cp "$OUT/instructions.json" "$BASE"
  echo "ci-regress: baseline updated: $BASE"
  exit 0
fi
"$PB" --log-level warn regress --baseline "$BASE" --current "$OUT/instructions.json" --instruction-threshold 0.05 \
  --summary "$OUT/regress.md" --history "$OUT/history.jsonl" --trend "$OUT/history.svg"
