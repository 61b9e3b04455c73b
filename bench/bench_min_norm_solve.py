"""The exact solve of the news experiment's quadratic regression (solver="exact", ridge 0) on one log's
statistics, with its two spans of the numerical null space (docs/design/lga_batch.md §4): "whole"
(every null direction solved against the whole basis, the reference) and "per-block" (a parameter
dropped inside an article block gets its block's null direction, the default). Both are timed on the
same statistics in the same run; printed: the seconds of each, their ratio, the dropped parameters
(inside the blocks / in the Schur complement) and the relative difference of the two θ.

    PYTHONPATH=python python3 bench/bench_min_norm_solve.py --events 1607525 --out /tmp/solve

``--statistics FILE`` reads statistics written by ``RewardStatistics.to_bytes`` (``--save FILE``
writes them) instead of reading the log again.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))


def log_statistics(path: str, protocol: str = "in-sample", fit_fraction: float = 2.0 / 3.0):
    """The quadratic statistics that ``lga recommend`` fits under `protocol` on the R6B file `path`."""
    from lga_cpp.recommend import split_log
    from lga_cpp.recommend.log import read_log
    from lga_cpp.recommend.methods import accumulate_statistics, active_columns

    log = read_log(path)
    fit, _ = split_log(log, protocol, fit_fraction)
    del log
    cols = active_columns(fit.contexts, 0)
    return accumulate_statistics(fit, fit.contexts[:, cols].tocsr(), ("quadratic",))["quadratic"]


def time_solves(stats, repeat: int = 1) -> dict:
    """{null_space: (best seconds, solution dict)} of both spans on `stats` (constant feature 0)."""
    from lga_cpp import _core

    out = {}
    for null_space in ("whole", "per-block"):
        best, sol = np.inf, None
        for _ in range(repeat):
            t0 = time.perf_counter()
            sol = _core.solve_statistics_min_norm(stats, 0.0, 0, null_space=null_space)
            best = min(best, time.perf_counter() - t0)
        out[null_space] = (best, sol)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data", help="an R6B file (default: simulate --events events with --seed)")
    ap.add_argument("--events", type=int, default=1_607_525)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--protocol", choices=("in-sample", "held-out"), default="in-sample")
    ap.add_argument("--statistics", help="statistics written by RewardStatistics.to_bytes (skips the log)")
    ap.add_argument("--save", help="write the statistics (RewardStatistics.to_bytes) to this file")
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--out", default="out/bench_min_norm_solve")
    args = ap.parse_args(argv)
    from lga_cpp import RewardStatistics

    if args.statistics:
        with open(args.statistics, "rb") as fh:
            stats = RewardStatistics.from_bytes(fh.read())
        source = args.statistics
    else:
        path = args.data
        if path is None:
            from lga_cpp.recommend.simulator import simulated_day

            path = simulated_day(args.out, args.events, args.seed)
        stats = log_statistics(path, args.protocol)
        source = f"{path} ({args.protocol})"
    if args.save:
        with open(args.save, "wb") as fh:
            fh.write(stats.to_bytes())
    res = time_solves(stats, args.repeat)
    (t_whole, whole), (t_block, block) = res["whole"], res["per-block"]
    a, b = np.asarray(whole["theta"]), np.asarray(block["theta"])
    d = a - b
    print(
        f"statistics {source}: {stats.n_events} events, q = {a.size}, active {whole['n_active']}, "
        f"rank {whole['rank']}, dropped {whole['n_null_in_blocks']} in the blocks + {whole['n_null_in_rest']} "
        f"in the Schur complement"
    )
    for name, t, sol in (("whole", t_whole, whole), ("per-block", t_block, block)):
        print(
            f"solve, null space {name!r:<12}: {t:8.2f} s  (factorisation {sol['factor_seconds']:.2f} s, "
            f"projection {sol['project_seconds']:.2f} s)"
        )
    print(f"whole / per-block = {t_whole / t_block:.2f}")
    print(
        f"max |θ_whole − θ_per-block| / max |θ_whole| = {np.abs(d).max() / np.abs(a).max():.3e}; "
        f"‖Δθ‖₂ / ‖θ_whole‖₂ = {np.linalg.norm(d) / np.linalg.norm(a):.3e}"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
