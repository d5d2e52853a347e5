#!/usr/bin/env bash
# Installs the Debian 12 packages phasebench builds and runs with, and only those missing.
# Idempotent; needs root (or sudo) the first time. No other network source is used.
set -euo pipefail

packages=(
  cmake g++ make pkg-config
  libopenexr-dev libpng-dev libjpeg-dev  # image files (core/src/image_io.cpp)
  openimageio-tools  # oiiotool for scripts/contact-sheet.sh
  libopencv-dev
  libeigen3-dev libfftw3-dev nlohmann-json3-dev libcli11-dev libspdlog-dev libfmt-dev
  libgtest-dev libbenchmark-dev
  libopenblas0-pthread libblas-dev  # Eigen links libblas.so; at run time the alternative is OpenBLAS
  gnuplot-nox
  blender  # 3.4, Cycles on CPU: procedural RGBD scenes (scenes/, render/)
  gimp-data mypaint-data-extras  # photographic textures for the renders (GPL-3+ patterns, CC0 papers): reports/render/texture-provenance.json
  chromium  # headless: the report.html test
  valgrind  # callgrind instruction counts: the deterministic regression mode in .ci/run
  libtorch-dev  # LibTorch 1.13 (CPU): LISTA and FCN training
  snakemake  # workflow/Snakefile: render -> simulate per scene, locally or on Slurm
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} Debian packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
