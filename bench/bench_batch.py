"""Benchmark of the batch reward regression (the statistics + solve half of the pipeline).

Generated data of R6B size: 1,607,525 events, p' = 117 context features (column 0 the constant, 116
sparse binary user features, ~15 active per logged-in visit, ~62% logged in, the others only the
constant), m' = 49 one-hot articles, binary click rewards. Measures, in one run:

* lga_cpp: time to accumulate RewardStatistics (quadratic design) and time of the exact solve
  (QuadraticRewardRegressor(solver="exact").fit_statistics), peak memory (getrusage);
* the same pipeline written plainly in NumPy/SciPy: the sparse design matrix Z (q columns: every upper
  triangle entry of φφᵀ, zero columns dropped at the solve) of a subsample, ZᵀZ and Zᵀr with scipy.sparse,
  scaled linearly to the full event count, plus a dense Cholesky solve (scipy.linalg.cho_factor) of a
  q_s×q_s system scaled by (q/q_s)³ (or of the full q with full_numpy_solve=True);

and prints the ratio. Run: ``PYTHONPATH=python python3 bench/bench_batch.py [n_events]``.
"""

from __future__ import annotations

import resource
import sys
import time

import numpy as np
import scipy.sparse as sp

R6B_EVENTS = 1_607_525


def make_r6b_like(n_events=R6B_EVENTS, n_user_features=116, n_articles=49, active=15, logged_in=0.62, seed=0):
    """(contexts CSR N×(1+n_user_features), article indices (N,), click rewards (N,))."""
    rng = np.random.default_rng(seed)
    p = n_user_features + 1
    k = np.where(rng.random(n_events) < logged_in, np.clip(rng.poisson(active, n_events), 1, 30), 0)
    indptr = np.zeros(n_events + 1, np.int64)
    indptr[1:] = np.cumsum(k + 1)
    indices = np.empty(indptr[-1], np.int64)
    chunk = 100_000
    for s in range(0, n_events, chunk):
        e = min(n_events, s + chunk)
        top = np.argpartition(rng.random((e - s, n_user_features)), 30, axis=1)[:, :30] + 1
        keep = np.arange(30)[None, :] < k[s:e, None]
        top = np.where(keep, top, np.iinfo(np.int64).max)
        top.sort(axis=1)
        rows = np.concatenate([np.zeros((e - s, 1), np.int64), top], axis=1)
        mask = np.concatenate([np.ones((e - s, 1), bool), keep], axis=1)
        indices[indptr[s] : indptr[e]] = rows[mask]
    contexts = sp.csr_matrix((np.ones(len(indices)), indices, indptr), shape=(n_events, p))
    actions = rng.integers(0, n_articles, n_events)
    # clicks: a hidden bilinear preference plus noise
    W = rng.normal(scale=0.02, size=(p, n_articles))
    logits = -3.2 + np.asarray(contexts @ W)[np.arange(n_events), actions]
    rewards = (rng.random(n_events) < 1.0 / (1.0 + np.exp(-logits))).astype(np.float64)
    return contexts, actions, rewards


def numpy_design(contexts, actions, n_actions):
    """Plain SciPy: sparse Z with every upper-triangle entry of φφᵀ (×2 off the diagonal), φ = [ψc; e_a]."""
    N, p = contexts.shape
    d = p + n_actions
    phi = sp.hstack([contexts, sp.csr_matrix((np.ones(N), actions, np.arange(N + 1)), shape=(N, n_actions))]).tocsr()
    iu, ju = np.triu_indices(d)
    col_of = -np.ones((d, d), np.int64)
    col_of[iu, ju] = np.arange(len(iu))
    rows, cols, vals = [], [], []
    for e in range(N):
        nz = phi.indices[phi.indptr[e] : phi.indptr[e + 1]]
        v = phi.data[phi.indptr[e] : phi.indptr[e + 1]]
        a, b = np.triu_indices(len(nz))
        rows.append(np.full(len(a), e))
        cols.append(col_of[nz[a], nz[b]])
        vals.append(np.where(a == b, 1.0, 2.0) * v[a] * v[b])
    return sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(N, len(iu)))


def run(
    n_events=R6B_EVENTS,
    numpy_events=20_000,
    numpy_solve_size=3000,
    full_numpy_solve=False,
    n_threads=0,
    seed=0,
    paper_probe_epochs=5,
):
    """Times lga_cpp and the plain NumPy/SciPy pipeline; returns a dict of figures (seconds, MB, ratios)."""
    import scipy.linalg as sla

    from lga_cpp import QuadraticRewardRegressor, RewardStatistics

    out = {"n_events": n_events}
    t = time.perf_counter()
    X, a, r = make_r6b_like(n_events, seed=seed)
    out["generate_s"] = time.perf_counter() - t
    m = 49
    out["nnz_per_event"] = X.nnz / n_events

    stats = RewardStatistics("quadratic", X.shape[1], m, True)
    t, c = time.perf_counter(), time.process_time()
    stats.accumulate(X, a, r, n_threads)
    out["lga_accumulate_s"] = time.perf_counter() - t
    out["lga_accumulate_cpu_s"] = time.process_time() - c
    reg = QuadraticRewardRegressor(solver="exact")
    t, c = time.perf_counter(), time.process_time()
    reg.fit_statistics(stats)
    out["lga_solve_s"] = time.perf_counter() - t
    out["lga_solve_cpu_s"] = time.process_time() - c
    out["lga_total_s"] = out["lga_accumulate_s"] + out["lga_solve_s"]
    out["n_parameters"] = stats.n_parameters
    out["train_rmse"] = reg.train_rmse_
    out["peak_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    if paper_probe_epochs > 0:  # solver="paper": cost of one epoch on G, extrapolated to 10000 + 1000 epochs
        t = time.perf_counter()
        QuadraticRewardRegressor(solver="paper", epochs=paper_probe_epochs, whitened_epochs=0).fit_statistics(stats)
        out["paper_epoch_s"] = (time.perf_counter() - t) / paper_probe_epochs
        out["paper_11000_epochs_s_est"] = 11000 * out["paper_epoch_s"]

    # NumPy/SciPy peer on a subsample, scaled linearly in N.
    ns = min(numpy_events, n_events)
    t, c = time.perf_counter(), time.process_time()
    Z = numpy_design(X[:ns], a[:ns], m)
    ZtZ = (Z.T @ Z).toarray()
    Ztr = Z.T @ r[:ns]
    t_acc = (time.perf_counter() - t) * n_events / ns
    out["numpy_accumulate_cpu_s"] = (time.process_time() - c) * n_events / ns
    keep = np.flatnonzero(np.diag(ZtZ) > 0)
    q = stats.n_parameters if full_numpy_solve else None
    # dense solve of the (G + λI) system
    qs = len(keep) if full_numpy_solve else min(numpy_solve_size, len(keep))
    A = ZtZ[np.ix_(keep[:qs], keep[:qs])] * (n_events / ns)
    lam = 1e-8 * np.linalg.norm(A, 2) if qs <= 4000 else 1e-8 * np.trace(A)
    A[np.diag_indices_from(A)] += lam
    t, c = time.perf_counter(), time.process_time()
    cf = sla.cho_factor(A, lower=True, check_finite=False)
    sla.cho_solve(cf, Ztr[keep[:qs]], check_finite=False)
    t_solve = time.perf_counter() - t
    out["numpy_solve_cpu_s"] = (time.process_time() - c) * (stats.n_parameters / qs) ** 3
    q_full = stats.n_parameters
    out["numpy_accumulate_s"] = t_acc
    out["numpy_solve_s"] = t_solve * (q_full / qs) ** 3
    out["numpy_solve_size"] = qs
    out["numpy_total_s"] = out["numpy_accumulate_s"] + out["numpy_solve_s"]
    out["ratio_accumulate"] = out["numpy_accumulate_s"] / out["lga_accumulate_s"]
    out["ratio_solve"] = out["numpy_solve_s"] / out["lga_solve_s"]
    out["ratio_total"] = out["numpy_total_s"] / out["lga_total_s"]
    out["ratio_total_cpu"] = (out["numpy_accumulate_cpu_s"] + out["numpy_solve_cpu_s"]) / (
        out["lga_accumulate_cpu_s"] + out["lga_solve_cpu_s"]
    )
    del q
    return out


if __name__ == "__main__":
    n = int(sys.argv[1]) if len(sys.argv) > 1 else R6B_EVENTS
    res = run(n)
    for k, v in res.items():
        print(f"{k:>22}: {v:.4g}" if isinstance(v, float) else f"{k:>22}: {v}")
    print(
        f"statistics + exact solve: {res['lga_total_s']:.1f} s (target < 60 s); "
        f"NumPy/SciPy pipeline scaled: {res['numpy_total_s']:.1f} s; ratio {res['ratio_total']:.1f}x (target >= 20x)"
    )
