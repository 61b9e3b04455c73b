#!/usr/bin/env bash
# Install what is missing on a Debian 12 machine: the -dev packages with apt-get, then this
# package (and its test extras) with pip into the active Python environment.
set -euo pipefail
cd "$(dirname "$0")/.."

DEB_PACKAGES=(g++ pkg-config libeigen3-dev libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev libgtest-dev zlib1g-dev)
missing=()
for p in "${DEB_PACKAGES[@]}"; do
  dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p")
done
if ((${#missing[@]})); then
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  echo "[install] apt-get install ${missing[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}" >/dev/null
fi
command -v cmake >/dev/null 2>&1 || python3 -m pip install -q cmake

PY=${PYTHON:-python3}
echo "[install] pip install .${LGA_EXTRAS:-}"
"$PY" -m pip install -q --disable-pip-version-check ".${LGA_EXTRAS:-}"
