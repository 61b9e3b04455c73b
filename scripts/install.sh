#!/usr/bin/env bash
# Install what is missing on a Debian 12 machine: the -dev packages with apt-get, then this package
# (with the extras in $LGA_EXTRAS, e.g. "[test]") with pip.
#
# The Python environment: the active virtual environment ($VIRTUAL_ENV) or conda environment
# ($CONDA_PREFIX) if there is one; else .venv in the checkout, created with `python3 -m venv`
# (Debian's own python3 refuses pip installs, PEP 668; python3-venv is installed if missing).
# Sourced by run.sh and test.sh, it leaves LGA_PYTHON set and that environment's bin/ first on PATH.
set -euo pipefail
LGA_ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)

SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
apt_updated=0
apt_install() {
  if [ "$apt_updated" -eq 0 ]; then
    $SUDO apt-get update -qq
    apt_updated=1
  fi
  echo "[install] apt-get install $*"
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "$@" >/dev/null
}

DEB_PACKAGES=(g++ pkg-config libeigen3-dev libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev
  libgtest-dev zlib1g-dev ${LGA_DEB_EXTRA:-})
missing=()
for p in "${DEB_PACKAGES[@]}"; do
  dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p")
done
if ((${#missing[@]})); then apt_install "${missing[@]}"; fi

if [ -n "${VIRTUAL_ENV:-}" ]; then
  LGA_PYTHON="$VIRTUAL_ENV/bin/python"
elif [ -n "${CONDA_PREFIX:-}" ]; then
  LGA_PYTHON="$CONDA_PREFIX/bin/python"
else
  venv="$LGA_ROOT/.venv"
  if [ ! -x "$venv/bin/python" ]; then
    echo "[install] creating $venv (python3 -m venv)"
    if ! python3 -m venv "$venv" >/dev/null 2>&1; then
      rm -rf "$venv"
      apt_install python3-venv
      python3 -m venv "$venv"
    fi
  fi
  LGA_PYTHON="$venv/bin/python"
fi
export LGA_PYTHON
export PATH="$(dirname "$LGA_PYTHON"):$PATH"
echo "[install] Python: $LGA_PYTHON ($("$LGA_PYTHON" --version 2>&1))"

command -v cmake >/dev/null 2>&1 || "$LGA_PYTHON" -m pip install -q --disable-pip-version-check cmake

echo "[install] pip install .${LGA_EXTRAS:-}"
(cd "$LGA_ROOT" && "$LGA_PYTHON" -m pip install -q --disable-pip-version-check ".${LGA_EXTRAS:-}")
