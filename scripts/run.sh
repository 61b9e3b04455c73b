#!/usr/bin/env bash
# Command 1 of README.md: set up what is missing (scripts/install.sh), then run the main job on the
# embedded default: the batch-LGA demo on generated data, then the news-recommendation experiment
# (paper Sec. IV, Fig. 3) on a quick seeded simulated day. Outputs go under $LGA_OUT (default out/).
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/install.sh
OUT=${LGA_OUT:-out}
mkdir -p "$OUT"
"$LGA_PYTHON" -m lga_cpp demo --out "$OUT/demo"
"$LGA_PYTHON" -m lga_cpp recommend --out "$OUT/recommend"
