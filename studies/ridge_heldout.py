"""Does a ridge chosen on a validation split let the context models beat the best context-free
policy held out? (A question of the news-recommendation results, not a speed benchmark.)

With ridge = 0 the exact minimum-norm fit of the 12,685-parameter quadratic model overfits a day's
~35k clicks: in-sample replay nCTR lies above the oracle while held out no method beats popularity.
Here the fit part of the held-out protocol (first 2/3 of the time-ordered log) is split again, time-
ordered, into train (its first --validation-fraction) and validation (the rest); every ridge of the
grid (the per-event λ of `RecommenderMethods(ridge=...)`: (1/2N)‖Zθ − r‖² + (λ/2)‖θ‖²) is fitted on
train and scored on validation; the chosen ridge (--select per-n: per method and n; mean: per
method, by the mean validation nCTR over n ≥ 1) is refitted on the whole fit part and scored on the
held-out third, next to every other ridge of the grid. Statistics are accumulated once per split
(the ridge enters only the solve); all policies are scored in one pass (model_recommend_many).
Usage: PYTHONPATH=python python3 studies/ridge_heldout.py [--data FILE | --events 1607525] [--seed 0]
       [--validation-fraction 0.667] [--ridges 0,1e-6,1e-5,1e-4,1e-3,1e-2] [--select per-n|mean]
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))

from lga_cpp.recommend import RecommenderMethods, log_nctr, model_recommend_many, split_log
from lga_cpp.recommend.log import read_log

METHODS = ("lga", "blr-svd")
NS = [1, 2, 5, 10, 20]


def scores(log_fit, log_eval, ridge, statistics=None):
    """{(method, n): NCTR} on log_eval of the models fitted on log_fit, the popularity NCTR, and the
    statistics (to reuse for the next ridge on the same log_fit)."""
    m = RecommenderMethods(n_components=NS, methods=METHODS, gauges=("ranking",), ridge=ridge or None)
    m.fit(log_fit, statistics=statistics)
    keys = list(m.policies_)
    pols = [m.policies_[k] for k in keys] + [m.popularity_]
    ch = model_recommend_many(pols, log_eval.pool_indptr, log_eval.pool_indices, log_eval.contexts)
    out = {(k[0], k[3]): log_nctr(log_eval, ch[i]) for i, k in enumerate(keys)}
    return out, log_nctr(log_eval, ch[len(keys)]), m.statistics_


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--data", help="an R6B-format file (default: simulate a day)")
    ap.add_argument("--events", type=int, default=1_607_525)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", default="out/ridge_heldout", help="where a simulated day is written")
    ap.add_argument(
        "--validation-fraction",
        type=float,
        default=2 / 3,
        help="share of the fit part used to train for the validation (default 2/3)",
    )
    ap.add_argument("--ridges", default="0,1e-6,1e-5,1e-4,1e-3,1e-2", help="comma-separated ridge grid")
    ap.add_argument("--select", choices=("per-n", "mean"), default="per-n")
    args = ap.parse_args(argv)
    ridges = [float(r) for r in args.ridges.split(",")]
    if not ridges or any(not np.isfinite(r) or r < 0 for r in ridges):
        ap.error(f"--ridges must be finite numbers >= 0, got {args.ridges!r}")
    if 0.0 not in ridges:
        ridges = [0.0] + ridges
    path = args.data
    if path is None:
        from lga_cpp.recommend.simulator import simulated_day

        path = simulated_day(args.out, args.events, args.seed)
    t0 = time.perf_counter()
    log = read_log(path)
    fit, held = split_log(log, "held-out")
    train, val = split_log(fit, "held-out", args.validation_fraction)
    print(
        f"{path}: {len(log)} events; fit {len(fit)} (train {len(train)}, validation {len(val)}), held out {len(held)}"
    )
    val_scores, stats = {}, None
    for r in ridges:
        val_scores[r], pop_val, stats = scores(train, val, r, stats)
    keys = sorted(val_scores[0.0])
    if args.select == "per-n":
        best = {k: max(ridges, key=lambda r: (val_scores[r][k].nctr, -r)) for k in keys}
    else:
        mean = {
            (meth, r): np.mean([val_scores[r][k].nctr for k in keys if k[0] == meth])
            for meth in METHODS
            for r in ridges
        }
        pick = {meth: max(ridges, key=lambda r: (mean[(meth, r)], -r)) for meth in METHODS}
        best = {k: pick[k[0]] for k in keys}
    held_scores, stats = {}, None
    for r in ridges:
        held_scores[r], pop_held, stats = scores(fit, held, r, stats)
    print(
        f"popularity: validation {pop_val.nctr:.3f}, held out {pop_held.nctr:.3f} "
        f"[{pop_held.ci_low:.3f}, {pop_held.ci_high:.3f}]; selection {args.select}"
    )
    print(
        f"{'method':8s} {'n':>3s}  {'held out, ridge 0':>24s}  {'chosen':>7s}  {'valid.':>6s}  {'held out, chosen ridge':>24s}"
    )
    for k in keys:
        r, a, b = best[k], held_scores[0.0][k], held_scores[best[k]][k]
        print(
            f"{k[0]:8s} {k[1]:3d}  {a.nctr:.3f} [{a.ci_low:.3f}, {a.ci_high:.3f}]  {r:7.0e}  {val_scores[r][k].nctr:6.3f}"
            f"  {b.nctr:.3f} [{b.ci_low:.3f}, {b.ci_high:.3f}]"
        )
    for name, table in (("validation", val_scores), ("held-out", held_scores)):
        print(f"{name} nCTR by ridge (rows) and method/n (columns):")
        print("  ridge   " + " ".join(f"{k[0][:3]}{k[1]:<3d}" for k in keys))
        for r in ridges:
            print(f"  {r:6.0e}  " + " ".join(f"{table[r][k].nctr:6.3f}" for k in keys))
    print(f"total {time.perf_counter() - t0:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
