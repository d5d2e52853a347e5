#!/usr/bin/env bash
# End-to-end command times as a user runs them (README "Start-up"): each command N times on this
# machine, median and range in seconds, into reports/startup/times.json. Needs a built tree.
#   scripts/measure-startup.sh [N]
set -euo pipefail
cd "$(dirname "$0")/.."
PB=build/release/apps/phasebench
N=${1:-7}
OUT=reports/startup
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
mkdir -p "$OUT"
"$PB" --log-level warn simulate --rgb ../shared/data/kodak/kodim05.png --psi 8 --out "$TMP/cap" > /dev/null
"$PB" --log-level warn restore --method omp --raw "$TMP/cap/raw.png" --out "$TMP/warm.png" > /dev/null  # fills the context-blur cache
# A full-HD raw (uniform random 8-bit mosaic, fixed seed, as bench_fcn's): the FCN's timing does not
# depend on the content (dense convolutions), and no full-HD photograph ships with the repository.
python3 - "$TMP/raw1080.png" <<'PY'
import random, struct, sys, zlib
w, h = 1920, 1080
rnd = random.Random(5)
rows = b"".join(b"\0" + bytes(rnd.randrange(51, 205) for _ in range(w)) for _ in range(h))
def chunk(t, d):
    return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d))
png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 0, 0, 0, 0)) + chunk(b"IDAT", zlib.compress(rows, 6)) + chunk(b"IEND", b"")
open(sys.argv[1], "wb").write(png)
PY
declare -A CMDS=(
  [version]="$PB --version"
  [simulate_help]="$PB simulate --help"
  [simulate_kodim05_psi8]="$PB --log-level warn simulate --rgb ../shared/data/kodak/kodim05.png --psi 8 --out $TMP/sim"
  [restore_omp_768x512]="$PB --log-level warn restore --method omp --raw $TMP/cap/raw.png --out $TMP/o.png"
  [restore_lista_t4_768x512]="$PB --log-level warn restore --method lista-t4 --raw $TMP/cap/raw.png --out $TMP/l.png"
  [depth_fcn_768x512]="$PB --log-level warn depth --method fcn-discrete --raw $TMP/cap/raw.png --out $TMP/d.exr"
  [depth_fcn_continuous_1920x1080]="$PB --log-level warn depth --method fcn --raw $TMP/raw1080.png --out $TMP/d1080.exr"
)
{
  echo "{"
  echo "  \"machine\": \"$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(nproc) cores\","
  echo "  \"commit\": \"$(git rev-parse HEAD)\", \"runs\": $N, \"date_utc\": \"$(date -u +%FT%TZ)\","
  echo "  \"seconds\": {"
  first=1
  for name in $(echo "${!CMDS[@]}" | tr ' ' '\n' | sort); do
    ts=()
    for _ in $(seq "$N"); do
      s=$(date +%s%N); ${CMDS[$name]} > /dev/null 2>&1; e=$(date +%s%N)
      ts+=("$(awk "BEGIN {print ($e - $s) / 1e9}")")
    done
    sorted=$(printf '%s\n' "${ts[@]}" | sort -g)
    med=$(echo "$sorted" | sed -n "$(( (N + 1) / 2 ))p"); lo=$(echo "$sorted" | head -1); hi=$(echo "$sorted" | tail -1)
    [ $first -eq 1 ] || echo ","
    first=0
    printf '    "%s": {"median": %.3f, "min": %.3f, "max": %.3f}' "$name" "$med" "$lo" "$hi"
  done
  echo ""
  echo "  }"
  echo "}"
} > "$OUT/times.json"
cat "$OUT/times.json"
