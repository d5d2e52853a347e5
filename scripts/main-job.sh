#!/usr/bin/env bash
# The main job on the built-in default (make run): the thesis-kowa optics at a glance, then the
# default leaderboard suite end to end (configs/suites/default.json): quick Blender scenes, Kodak images from
# ../shared/data imaged at Psi = 8 with the mask and with a clear aperture, and 2.5D planes scenes,
# through every method with the shipped models; leaderboard and report under out/leaderboard.
set -euo pipefail
PB=${1:-build/release/apps/phasebench}
OUT=${PHASEBENCH_OUT:-out/default}
mkdir -p "$OUT"
echo "== camera thesis-kowa (resolved config and derived optics) -> $OUT/camera.json"
"$PB" camera --camera thesis-kowa > "$OUT/camera.json"
"$PB" depth-to-psi --camera thesis-kowa --depth-m inf
for psi in -4 0 4 8 10; do
  "$PB" psf --camera thesis-kowa --psi "$psi" --out "$OUT/psf_psi${psi}.exr" --json > "$OUT/psf_psi${psi}.json"
done
"$PB" mtf --camera thesis-kowa --psi-range -4:10:0.5 --freq-fc 0.25 --plot "$OUT/mtf_vs_psi.svg" > "$OUT/mtf_vs_psi.json"
echo "== PSFs at Psi = -4 0 4 8 10 -> $OUT/psf_psi*.exr, MTF against Psi -> $OUT/mtf_vs_psi.svg"
echo "== quick Blender scenes (Cycles, CPU) -> out/render-quick (finished scenes are kept)"
"$PB" render --preset quick --count 4 --out out/render-quick --resume > "$OUT/render.json"
echo "== default leaderboard suite (datasets are built on first use under out/datasets)"
"$PB" bench --suite configs/suites/default.json --out out/leaderboard > "$OUT/bench.json"
# The FCN's applications on the first quick scene imaged with the learned mask: depth, refocus, point cloud.
ITEM=$(ls -d out/datasets/render-quick-fcn/items/*/ | head -1)
echo "== FCN depth (models/fcn/learned60-ft-180, the default) on $ITEM -> $OUT/fcn_psi*.exr, refocused at 1 m (f/1.4), point cloud"
"$PB" depth --method fcn --raw "$ITEM/raw.png" --out "$OUT/fcn_psi.exr" > "$OUT/fcn_depth.json"
"$PB" refocus --rgb "$ITEM/aif.exr" --depth "$OUT/fcn_psi_depth.exr" --focus-m 1.0 --f-number 1.4 --out "$OUT/fcn_refocus.png" > /dev/null
"$PB" pointcloud --rgb "$ITEM/aif.exr" --depth "$OUT/fcn_psi_depth.exr" --out "$OUT/fcn_cloud.ply" > /dev/null
echo "main job done: report out/leaderboard/report.html (tables: out/leaderboard/leaderboard.md)"
