"""The steps of the news pipeline (read, statistics, exact solve, LGA, BLR-SVD, PCA, PCA&QR, PCA&BLR,
evaluation) on one log, each beside its bound: the step's unavoidable work (bytes moved or flops) at
the machine's peak measured in the same run (a NumPy copy for bytes/s, a NumPy GEMM on every core for
flop/s). A step far above its bound is where the next speed-up is; one near it is done.

    PYTHONPATH=python python3 bench/recommend_steps.py --events 1607525 --out /tmp/steps

``compare_vw.py`` prints the same table for its ratio run.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))


def machine_peaks(n_bytes: int = 1 << 28, gemm: int = 2048) -> dict:
    """{"bytes_per_s": best of 3 NumPy copies of n_bytes (read + write counted),
    "flops_per_s": best of 3 NumPy GEMMs gemm × gemm × gemm (2 gemm³ flops), every BLAS thread}."""
    a = np.ones(n_bytes // 8)
    b = np.empty_like(a)
    bw = 0.0
    for _ in range(3):
        t0 = time.perf_counter()
        np.copyto(b, a)
        bw = max(bw, 2.0 * a.nbytes / (time.perf_counter() - t0))
    del a, b
    x = np.random.default_rng(0).random((gemm, gemm))
    fl = 0.0
    for _ in range(3):
        t0 = time.perf_counter()
        x @ x
        fl = max(fl, 2.0 * gemm**3 / (time.perf_counter() - t0))
    return {"bytes_per_s": bw, "flops_per_s": fl}


def step_work(log, model, n_file_bytes: int, n_policies: int) -> dict:
    """{step: (bytes, flops)} of the unavoidable work of each step (the bound is the larger of
    bytes / bandwidth and flops / peak):
    - parse: the file read once; assembly: the ClickLog arrays written once;
    - statistics: G (q² doubles) written once; bilinear statistics / LGA / BLR-SVD: none counted;
    - exact solve: the Schur complement S −= WᵀW (lower half: nr²·nw multiply-adds = 2·nr²·nw/2 flops)
      and its Cholesky (nr³/3), nr = the Kcc parameters seen, nw = the others seen;
    - PCA: the axes only when the PCA statistics are read off those of ψc (projected); else also the
      projection Xr·W (2·nnz·n flops) and x written;
    - PCA&QR / PCA&BLR, projected (``pca_statistics_``): T G Tᵀ, the product of T's context-pair rows
      with G's context-pair rows (2·pk·pc·q flops, pk = the pairs of x, pc = those of ψc) and one
      L·B·Lᵀ per article (2·m·(x·p² + x²·p)); accumulated: one rank-1 update of the dense
      statistics per event (z_t² flops, z_t the features of an event: the Kcc and Kca (or Bca)
      entries of its article); both also the Cholesky of each prefix's sub-block (q_n³/3, n = 0..N);
    - evaluate: one comparison per pool entry and policy (P·Σ|A(t)|)."""
    st = model.statistics_["quadratic"]
    pa = model.active_columns_.shape[0]
    q = int(np.asarray(st.moment).shape[0])
    diag = np.diag(np.asarray(st.gram)) > 0
    cc = np.array([st.cc_index(i, j) for i in range(pa) for j in range(i, pa)], dtype=np.int64)
    nr = int(np.count_nonzero(diag[cc]))
    nw = int(np.count_nonzero(diag)) - nr
    n = len(log)
    nmax = model.pca_axes_.shape[1]
    x = nmax + 1
    nnz = log.contexts.nnz
    how = getattr(model, "pca_statistics_", {})
    projected = {mm: how.get(mm) == "projected" for mm in ("pca-qr", "pca-blr")}
    pk, pc, m = x * (x + 1) // 2, pa * (pa + 1) // 2, log.n_articles
    per_article = 2.0 * m * (x * pa**2 + x**2 * pa)
    # the Cholesky of every prefix's sub-block (q_n³/3), n = 0..nmax
    solves = {
        "pca-qr": sum(((k * (k + 1)) // 2 + k * m + m) ** 3 / 3.0 for k in range(1, x + 1)),
        "pca-blr": sum((k * m) ** 3 / 3.0 for k in range(1, x + 1)),
    }
    clog_bytes = (
        log.timestamps.nbytes
        + log.displayed.nbytes
        + log.clicks.nbytes
        + log.pool_indptr.nbytes
        + log.pool_indices.nbytes
        + log.contexts.data.nbytes
        + log.contexts.indices.nbytes
        + log.contexts.indptr.nbytes
    )
    return {
        "parse": (n_file_bytes, 0.0),
        "assembly": (clog_bytes, 0.0),
        "statistics": (8.0 * q * q, 0.0),
        "exact solve": (8.0 * q * q, float(nr) * nr * nw + nr**3 / 3.0),
        "pca": (8.0 * n * x, 2.0 * nnz * nmax) if not all(projected.values()) else (0.0, 0.0),
        "pca-qr": (
            0.0,
            solves["pca-qr"]
            + (2.0 * pk * pc * q + per_article if projected["pca-qr"] else float(n) * (pk + x + 1) ** 2),
        ),
        "pca-blr": (0.0, solves["pca-blr"] + (per_article if projected["pca-blr"] else float(n) * x**2)),
        "evaluate": (0.0, float(n_policies) * log.pool_indices.shape[0]),
    }


def step_table(times: dict, work: dict, peaks: dict) -> str:
    """A text table: step, measured s, bound s (work at the peaks), measured / bound."""
    lines = [f"{'step':<22}{'s':>9}{'bound s':>10}{'x bound':>9}   work"]
    for step, t in times.items():
        b, f = work.get(step, (0.0, 0.0))
        bound = max(b / peaks["bytes_per_s"], f / peaks["flops_per_s"])
        what = ", ".join(w for w in (f"{b / 1e9:.2f} GB" if b else "", f"{f / 1e9:.1f} Gflop" if f else "") if w)
        ratio = f"{t / bound:9.1f}" if bound > 0 else f"{'-':>9}"
        lines.append(f"{step:<22}{t:9.2f}{bound:10.3f}{ratio}   {what}")
    lines.append(
        f"machine: {peaks['bytes_per_s'] / 1e9:.1f} GB/s (NumPy copy), {peaks['flops_per_s'] / 1e9:.1f} Gflop/s (NumPy GEMM)"
    )
    return "\n".join(lines)


def run_steps(path: str, components: int = 20, low_rank: bool = True) -> tuple[float, dict, object, object]:
    """Read `path`, fit every method (exact, ranking gauge) for n = 0..components and evaluate every
    policy, as compare_vw.py's ratio run (`low_rank`: the nested families from their factors, else every
    policy from its W_); returns (total s, {step: s}, log, model)."""
    from lga_cpp.recommend import RecommenderMethods, model_recommend_many
    from lga_cpp.recommend.log import read_log

    t_all = time.perf_counter()
    read_t: dict = {}
    log = read_log(path, timings=read_t)
    model = RecommenderMethods(n_components=components, solvers=("exact",), gauges=("ranking",)).fit(log)
    t0 = time.perf_counter()
    chosen = model_recommend_many(
        list(model.policies_.values()), log.pool_indptr, log.pool_indices, log.contexts, low_rank=low_rank
    )
    t_eval = time.perf_counter() - t0
    total = time.perf_counter() - t_all
    del chosen
    tm = model.timings_
    times = {
        "parse": read_t["parse_s"],
        "assembly": read_t["assembly_s"],
        "statistics": tm["statistics"],
        "exact solve": tm["quadratic[exact,ranking]"],
        "lga n=0..N": tm["lga[exact,ranking]"],
        "blr-svd": tm["blr-svd[exact]"],
        "pca": tm["pca"],
        "pca-qr": tm["pca-qr"],
        "pca-blr": tm["pca-blr"],
        "evaluate": t_eval,
    }
    times["(rest)"] = total - sum(times.values())
    return total, times, log, model


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data", help="an R6B file (default: simulate --events events with --seed)")
    ap.add_argument("--events", type=int, default=1_607_525)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--components", type=int, default=20)
    ap.add_argument("--out", default="out/recommend_steps")
    ap.add_argument(
        "--exact-evaluation",
        action="store_true",
        help="score every policy from its W_ (the nested families too, not from their low-rank factors)",
    )
    ap.add_argument(
        "--agreement",
        action="store_true",
        help="then score the nested policies both ways, and compare the PCA policies fitted on projected statistics "
        "with those of the statistics accumulated from the events, in-sample and held-out (a second fit); print how "
        "many choices agree, the largest exact-score gap of a disagreement and the largest nCTR difference",
    )
    args = ap.parse_args(argv)
    path = args.data
    if path is None:
        from lga_cpp.recommend.simulator import simulated_day

        path = simulated_day(args.out, args.events, args.seed)
    peaks = machine_peaks()
    total, times, log, model = run_steps(path, args.components, low_rank=not args.exact_evaluation)
    work = step_work(log, model, os.path.getsize(path), len(model.policies_))
    print(f"file {path}: {len(log)} events, {len(model.policies_)} policies; total {total:.2f} s")
    print(f"evaluation: {'every policy from W_' if args.exact_evaluation else 'nested families from their factors'}")
    print(step_table(times, work, peaks))
    if args.agreement:
        from lga_cpp.recommend import RecommenderMethods, split_log

        def oracle(part):  # the PCA methods alone: their statistics accumulated from the events
            pca = RecommenderMethods(n_components=args.components, methods=("pca-qr", "pca-blr"), solvers=("exact",))
            return pca.fit(part)

        print("in-sample (the fit above):", agreement(log, model))
        print("in-sample (the fit above):", pca_agreement(log, model, oracle(log)))
        fit_log, eval_log = split_log(log, "held-out")
        model = None
        held = RecommenderMethods(n_components=args.components, solvers=("exact",), gauges=("ranking",)).fit(fit_log)
        print("held-out (fit on the first 2/3, scored on the rest):", agreement(eval_log, held))
        print("held-out (fit on the first 2/3, scored on the rest):", pca_agreement(eval_log, held, oracle(fit_log)))
    return 0


def pca_agreement(log, model, oracle) -> str:
    """The choices of the PCA&QR and PCA&BLR policies of `model` (statistics projected from those of
    ψc) against `oracle`'s (statistics accumulated from the events) on `log`, as :func:`agreement`."""
    from lga_cpp.recommend import model_recommend_many

    keys = sorted(k for k in oracle.policies_ if k in model.policies_)
    ref = [oracle.policies_[k] for k in keys]
    got = model_recommend_many([model.policies_[k] for k in keys], log.pool_indptr, log.pool_indices, log.contexts)
    exact = model_recommend_many(ref, log.pool_indptr, log.pool_indices, log.contexts)
    return choice_agreement("PCA policies, projected vs accumulated statistics", log, ref, got, exact)


def agreement(log, model) -> str:
    """The choices of the low-rank scoring of the nested families against the exact W_ path on `log`:
    choices agreeing, the largest relative exact-score gap of a disagreement, the largest nCTR difference."""
    from lga_cpp.recommend import model_recommend_many

    sub = [p for p in model.policies_.values() if p.factors is not None]
    got = model_recommend_many(sub, log.pool_indptr, log.pool_indices, log.contexts)
    exact = model_recommend_many(sub, log.pool_indptr, log.pool_indices, log.contexts, low_rank=False)
    return choice_agreement("low-rank vs exact", log, sub, got, exact)


def choice_agreement(label: str, log, ref, got, exact) -> str:
    """How the choices `got` (P × N) agree with `exact` of the policies `ref` on `log`: choices
    agreeing, visits with any disagreement, the largest relative exact-score gap of a disagreement
    (``relative_score_gaps`` of ref's exact scores) and the largest nCTR difference."""
    from lga_cpp.recommend import log_nctr
    from lga_cpp.recommend.evaluation import relative_score_gaps

    differ = got != exact
    worst_gap, worst_nctr, worst = 0.0, 0.0, 0
    for k in range(len(ref)):
        t = np.flatnonzero(differ[k])
        if t.size:
            gaps = relative_score_gaps(
                ref[k], log.contexts, log.pool_indptr, log.pool_indices, t, exact[k, t], got[k, t]
            )
            worst_gap = max(worst_gap, float(np.abs(gaps).max()))
        d = abs(log_nctr(log, got[k]).nctr - log_nctr(log, exact[k]).nctr)
        if d >= worst_nctr:
            worst_nctr, worst = d, k
    n = differ.size
    return (
        f"{label}: {len(ref)} policies x {len(log)} visits; choices agreeing {n - int(differ.sum())} of {n} "
        f"({100.0 * (1 - differ.mean()):.5f}%); visits with any disagreement {int(np.count_nonzero(differ.any(axis=0)))}; "
        f"largest relative exact-score gap of a disagreement {worst_gap:.3g}; "
        f"largest nCTR difference {worst_nctr:.3g} ({ref[worst].method}, n = {ref[worst].n})"
    )


if __name__ == "__main__":
    raise SystemExit(main())
