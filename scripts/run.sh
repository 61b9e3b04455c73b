#!/usr/bin/env bash
# Command 1 of README.md: set up what is missing, then run the main job on the embedded default:
# the batch-LGA demo on generated data, then the news-recommendation experiment (paper Sec. IV,
# Fig. 3) on a quick seeded simulated day. Outputs go under $LGA_OUT (default out/).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install.sh
OUT=${LGA_OUT:-out}
mkdir -p "$OUT"
python3 -m lga_cpp demo --out "$OUT/demo"
python3 -m lga_cpp recommend --out "$OUT/recommend"
