"""Benchmark: the batch LGA pipeline on generated data of R6B's size, in one run.

Statistics accumulation + exact solve (bench_batch.run, which also times the same pipeline written
plainly in NumPy/SciPy on a subsample scaled up), then LGA for n = 0..20 on the fitted K, and the
peak memory. Prints the figures and the ratios; never a timed test.

    python3 bench/bench_foundation.py [n_events]      # default 1,607,525 (R6B day 1)
"""

from __future__ import annotations

import resource
import sys
import time
import warnings
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import bench_batch


def run(n_events: int = bench_batch.R6B_EVENTS, max_components: int = 20, seed: int = 0) -> dict:
    from lga_cpp import LatentGoalAnalysis, QuadraticRewardRegressor, RewardStatistics

    out = bench_batch.run(n_events, seed=seed)
    # Refit once (cheap next to the accumulation) to hand K to LGA.
    X, a, r = bench_batch.make_r6b_like(n_events, seed=seed)
    stats = RewardStatistics("quadratic", X.shape[1], 49, True)
    stats.accumulate(X, a, r, 0)
    reg = QuadraticRewardRegressor(solver="exact").fit_statistics(stats)
    times, iters, not_converged = [], [], 0
    t_all = time.perf_counter()
    for n in range(max_components + 1):
        t = time.perf_counter()
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            lga = LatentGoalAnalysis(n_components=n).fit(reg.K_, reg.n_context_features_)
        not_converged += sum("converge" in str(w.message) for w in caught)
        times.append(time.perf_counter() - t)
        iters.append(int(getattr(lga, "n_iter_", 0)))
    out["lga_all_n_s"] = time.perf_counter() - t_all
    out["lga_per_n_s"] = times
    out["lga_iterations"] = iters
    out["lga_not_converged"] = not_converged
    out["pipeline_total_s"] = out["lga_total_s"] + out["lga_all_n_s"]
    out["pipeline_ratio_vs_numpy"] = (out["numpy_total_s"] + out["lga_all_n_s"]) / out["pipeline_total_s"]
    out["peak_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    return out


def main() -> None:
    n = int(sys.argv[1]) if len(sys.argv) > 1 else bench_batch.R6B_EVENTS
    res = run(n)
    print(
        f"events {res['n_events']:,}, {res['nnz_per_event']:.1f} active features/event, "
        f"{res['n_parameters']:,} parameters"
    )
    print(
        f"  statistics    {res['lga_accumulate_s']:8.2f} s   NumPy/SciPy (scaled) {res['numpy_accumulate_s']:9.1f} s"
        f"   ratio {res['ratio_accumulate']:7.1f}x"
    )
    print(
        f"  exact solve   {res['lga_solve_s']:8.2f} s   NumPy/SciPy (scaled) {res['numpy_solve_s']:9.1f} s"
        f"   ratio {res['ratio_solve']:7.1f}x"
    )
    print(
        f"  LGA n=0..20   {res['lga_all_n_s']:8.2f} s   (per n: max {max(res['lga_per_n_s']):.3f} s; "
        f"not converged: {res['lga_not_converged']})"
    )
    print(
        f"  total         {res['pipeline_total_s']:8.2f} s   (target <= 60 s on 2 cores)   "
        f"ratio vs NumPy/SciPy {res['pipeline_ratio_vs_numpy']:.1f}x (target >= 20x)"
    )
    print(f"  peak memory   {res['peak_rss_mb']:8.0f} MB")


if __name__ == "__main__":
    main()
