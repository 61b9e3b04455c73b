"""Neighbour search of LocalLinearMap: cost of one predict per search mode, on the four maps of an
OnlineLGA grown on the reaching-like stream of bench_online_lga.py (the choice of
NeighbourSearch 'auto' is made from these numbers; see docs/online_lga.md).

Times are CPU time (time.process_time; the machine may be shared). Ratios are against 'brute'
(the dense scan of all centres), measured in the same run on the same map.
Usage: python3 bench/bench_local_linear_map.py [--grow 50000] [--seed 0]
"""

from __future__ import annotations

import argparse
import pathlib
import sys
import time

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from bench_online_lga import stream

from lga_cpp import OnlineLGA

MODES = ["auto", "occupied_cells", "neighbour_cells", "brute"]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--grow", type=int, default=50_000)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    C, A, R = stream(args.grow, rng)
    m = OnlineLGA(seed=args.seed)
    m.update_many(C, A, R)
    print(
        f"{'map':4s} {'dim':>5s} {'models':>7s} {'cells':>6s} {'contrib':>8s} " + " ".join(f"{k:>16s}" for k in MODES)
    )
    for name, lm in (("h", m.h), ("f", m.f), ("ec", m.ec), ("ea", m.ea)):
        X = np.ascontiguousarray((C if lm.input_dim == 6 else A)[-5000:])
        us = {}
        for mode in MODES:
            lm.neighbour_search = mode
            t = time.process_time()
            lm.predict(X)
            us[mode] = (time.process_time() - t) / len(X) * 1e6
        contrib = np.mean([len(lm.neighbours(x)) for x in X[:300]])
        cells = " ".join(f"{us[k]:7.2f}us ({us[k] / us['brute']:5.2f})" for k in MODES)
        print(
            f"{name:4s} {lm.input_dim:>2d}->{lm.output_dim:<2d} {lm.n_models:7d} {lm.n_cells:6d} {contrib:8.1f} {cells}"
        )


if __name__ == "__main__":
    main()
