#!/usr/bin/env bash
# Regenerate the committed type stub python/lga_cpp/_core.pyi from the built extension
# (pybind11-stubgen from PyPI). Run after changing a binding; tests/test_stub.py fails when the
# stub and the module disagree on the public names.
set -euo pipefail
cd "$(dirname "$0")/.."
python3 -m pip show pybind11-stubgen >/dev/null 2>&1 || python3 -m pip install -q pybind11-stubgen
tmp=$(mktemp -d)
PYTHONPATH=${PYTHONPATH:-python} python3 -m pybind11_stubgen lga_cpp._core -o "$tmp" --numpy-array-use-type-var --ignore-all-errors >/dev/null
cp "$tmp/lga_cpp/_core.pyi" python/lga_cpp/_core.pyi
rm -rf "$tmp"
echo "wrote python/lga_cpp/_core.pyi"
