"""Does a ridge chosen on a validation split let the context models beat the best context-free
policy held out? (A question of the news-recommendation results, not a speed benchmark.)

With ridge = 0 the exact minimum-norm fit of the 12,685-parameter quadratic model overfits a day's
~35k clicks: in-sample replay nCTR lies above the oracle while held out no method beats popularity.
Here the fit part of the held-out protocol (first 2/3 of the time-ordered log) is split again, time-
ordered, into train (its first 2/3) and validation (the rest); for each method and n the ridge
(per-event λ of `RecommenderMethods(ridge=...)`) with the best validation nCTR is chosen, the model
refitted on the whole fit part with it, and scored on the held-out third — next to ridge = 0 and the
references. Statistics are accumulated once per split (the ridge enters only the solve).
Usage: PYTHONPATH=python python3 bench/ridge_heldout.py [--data FILE | --events 1607525] [--seed 0]
"""

from __future__ import annotations

import argparse
import os
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))

from lga_cpp.recommend import RecommenderMethods, log_nctr, model_recommend, split_log  # noqa: E402
from lga_cpp.recommend.log import read_log  # noqa: E402
from lga_cpp.recommend.simulation import simulate  # noqa: E402

METHODS = ("lga", "blr-svd")
NS = [1, 2, 5, 10, 20]
RIDGES = [0.0, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2]


def scores(log_fit, log_eval, ridge, statistics=None):
    m = RecommenderMethods(n_components=NS, methods=METHODS, gauges=("ranking",), ridge=ridge)
    m.fit(log_fit, statistics=statistics)
    out = {}
    for (method, _g, _s, n), pol in m.policies_.items():
        out[(method, n)] = log_nctr(log_eval, model_recommend(pol, log_eval.pool_indptr, log_eval.pool_indices,
                                                              contexts=log_eval.contexts)).nctr
    pop = log_nctr(log_eval, model_recommend(m.popularity_, log_eval.pool_indptr, log_eval.pool_indices,
                                             contexts=log_eval.contexts)).nctr
    return out, pop, m.statistics_


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--data", help="an R6B-format file (default: simulate a day)")
    ap.add_argument("--events", type=int, default=1_607_525)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", default="/tmp/ridge_heldout")
    args = ap.parse_args(argv)
    path = args.data
    if path is None:
        os.makedirs(args.out, exist_ok=True)
        path = os.path.join(args.out, f"sim_seed{args.seed}_{args.events}.txt")
        if not os.path.exists(path):
            simulate(path, args.events, args.seed)
    t0 = time.perf_counter()
    log = read_log(path)
    fit, held = split_log(log, "held-out")
    train, val = split_log(fit, "held-out")
    print(f"{path}: {len(log)} events; fit {len(fit)} (train {len(train)}, validation {len(val)}), held out {len(held)}")
    val_scores, stats = {}, None
    for r in RIDGES:
        val_scores[r], pop_val, stats = scores(train, val, r, stats)
    best = {k: max(RIDGES, key=lambda r: val_scores[r][k]) for k in val_scores[0.0]}
    held_scores, stats = {}, None
    for r in RIDGES:  # every ridge held out too (the grid below), the chosen ones among them
        held_scores[r], pop_held, stats = scores(fit, held, r, stats)
    print(f"popularity: validation {pop_val:.3f}, held out {pop_held:.3f}")
    print(f"{'method':8s} {'n':>3s}  {'held-out nCTR, ridge 0':>22s}  {'chosen ridge':>12s}  {'validation':>10s}  "
          f"{'held-out nCTR, chosen':>21s}")
    for k in sorted(best):
        r = best[k]
        print(f"{k[0]:8s} {k[1]:3d}  {held_scores[0.0][k]:22.3f}  {r:12.0e}  {val_scores[r][k]:10.3f}  {held_scores[r][k]:21.3f}")
    for name, table in (("validation", val_scores), ("held-out", held_scores)):
        print(f"{name} nCTR by ridge (rows) and method/n (columns):")
        keys = sorted(best)
        print("  ridge   " + " ".join(f"{k[0][:3]}{k[1]:<3d}" for k in keys))
        for r in RIDGES:
            print(f"  {r:6.0e}  " + " ".join(f"{table[r][k]:6.3f}" for k in keys))
    print(f"total {time.perf_counter() - t0:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
