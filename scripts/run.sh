#!/usr/bin/env bash
# Command 1 of README.md: set up what is missing, then run the main job on the embedded default.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install.sh
OUT=${LGA_OUT:-out}
mkdir -p "$OUT"
python3 -m lga_cpp demo --out "$OUT/demo"
