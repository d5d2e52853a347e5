#!/usr/bin/env bash
# Natural photographs that Debian packages ship with a licence, for training only (never Kodak):
# scikit-learn's sample images (china.jpg, flower.jpg; CC BY 2.0, Flickr, stated in the package's
# sklearn/datasets/images/README.txt) and matplotlib's grace_hopper.jpg (sample data; the package's
# copyright file). The packages are downloaded (apt-get download, no root, nothing installed) and
# unpacked into ${1:-out/debian-photos}/, with provenance.json naming package, version, path and licence.
set -euo pipefail
OUT=${1:-out/debian-photos}
mkdir -p "$OUT/debs" "$OUT/images"
cd "$OUT/debs"
for p in python3-sklearn python-matplotlib-data; do
  ls ${p}_*.deb > /dev/null 2>&1 || apt-get download "$p" > /dev/null 2>&1 || { echo "debian-photos: cannot download $p" >&2; exit 1; }
done
cd - > /dev/null
rm -rf "$OUT/x" && mkdir -p "$OUT/x"
for d in "$OUT"/debs/*.deb; do dpkg-deb -x "$d" "$OUT/x"; done
S=$OUT/x/usr/lib/python3/dist-packages/sklearn/datasets/images
M=$OUT/x/usr/share/matplotlib/mpl-data/sample_data
cp -f "$S/china.jpg" "$S/flower.jpg" "$M/grace_hopper.jpg" "$OUT/images/"
v() { dpkg-deb -f "$OUT"/debs/"$1"_*.deb Version; }
cat > "$OUT/provenance.json" <<JSON
{"images": [
  {"file": "china.jpg", "package": "python3-sklearn", "version": "$(v python3-sklearn)", "path": "/usr/lib/python3/dist-packages/sklearn/datasets/images/china.jpg", "licence": "CC BY 2.0 (danielbuechele, Flickr), per the package's images/README.txt"},
  {"file": "flower.jpg", "package": "python3-sklearn", "version": "$(v python3-sklearn)", "path": "/usr/lib/python3/dist-packages/sklearn/datasets/images/flower.jpg", "licence": "CC BY 2.0 (Flickr; the package's images/README.txt credits danielbuechele, its source link is the photostream of vultilion)"},
  {"file": "grace_hopper.jpg", "package": "python-matplotlib-data", "version": "$(v python-matplotlib-data)", "path": "/usr/share/matplotlib/mpl-data/sample_data/grace_hopper.jpg", "licence": "matplotlib sample data, distributed under the package's copyright file (US Navy photograph, public domain)"}
], "use": "training only; never evaluation"}
JSON
rm -rf "$OUT/x"
echo "debian-photos: $(ls "$OUT/images" | wc -l) images in $OUT/images ($OUT/provenance.json)"
