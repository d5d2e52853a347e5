#!/usr/bin/env bash
# Contact sheet of a rendered set: each scene's sRGB preview above its depth map (inverse depth,
# brighter is nearer; background black), scenes side by side in rows of 3. Needs oiiotool
# (openimageio-tools).   scripts/contact-sheet.sh RENDER_DIR OUT.png|OUT.jpg [COLUMNS] [TILE_WIDTH]
set -euo pipefail
dir=$1
out=$2
cols=${3:-3}
tw=${4:-384}
th=$((tw / 2))
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
tiles=()
for s in "$dir"/items/*/; do
  n=$(basename "$s")
  [ -f "$s/meta.json" ] || continue
  oiiotool "$s/preview.png" --resize ${tw}x${th} -o "$tmp/$n-rgb.png"
  # 0.5 m / z: 1 at 0.5 m, 0.17 at 3 m, ~0 for the 1e10 background.
  oiiotool "$s/depth.exr" --ch Z --powc -1 --mulc 0.5 --clamp:min=0:max=1 --ch 0,0,0 \
    --resize ${tw}x${th} -o "$tmp/$n-depth.png"
  oiiotool "$tmp/$n-rgb.png" "$tmp/$n-depth.png" --mosaic 1x2 -o "$tmp/$n-tile.png"
  tiles+=("$tmp/$n-tile.png")
done
[ ${#tiles[@]} -gt 0 ] || { echo "contact-sheet: no finished scenes in $dir" >&2; exit 1; }
rows=$(( (${#tiles[@]} + cols - 1) / cols ))
oiiotool "${tiles[@]}" --mosaic:pad=6 ${cols}x${rows} --attrib Compression jpeg:85 -o "$out"
echo "contact-sheet: ${#tiles[@]} scenes -> $out"
