"""Timing of LatentGoalAnalysis for n = 0..20 on a K of R6B size (p' = 136, m' = 49).

``run() -> dict`` fits LGA for every n with the default solver, and measures two peers in the same
run: a NumPy/SciPy implementation of the same decomposition + search (numpy SVD, scipy L-BFGS-B
over X = LLᵀ with the analytic gradient) and, for small n, the paper's fixed-step solver. It prints
the times and the ratios. Target: all n ≤ 20 together in a few seconds.

    PYTHONPATH=python python3 bench/bench_lga.py
"""

from __future__ import annotations

import time
import warnings

import numpy as np
from scipy.optimize import minimize
from sklearn.exceptions import ConvergenceWarning

from lga_cpp import LatentGoalAnalysis

P_CONTEXT, M_ACTION, N_MAX = 136, 49, 20


def realistic_K(seed: int = 0, p: int = P_CONTEXT, m: int = M_ACTION) -> np.ndarray:
    """Random symmetric K with a click-sized, power-law spectrum of mixed signs."""
    rng = np.random.default_rng(seed)
    d = p + m
    q, _ = np.linalg.qr(rng.standard_normal((d, d)))
    lam = 0.05 * np.arange(1, d + 1, dtype=float) ** -1.0 * rng.choice([-1.0, 1.0], d)
    K = (q * lam) @ q.T
    return (K + K.T) / 2


def scipy_peer(K: np.ndarray, p: int, n: int) -> float:
    """The same decomposition in NumPy/SciPy (squared Frobenius, projected, one start); returns E."""
    U, S, Vt = np.linalg.svd(K[:p, p:], full_matrices=False)
    if n == 0:
        return 0.0
    Un, Vn, D = U[:, :n], Vt[:n].T, S[:n]
    c = D[0]
    A = Un.T @ K[:p, :p] @ Un / c
    B = Vn.T @ K[p:, p:] @ Vn / c
    d = D / c
    il = np.tril_indices(n)

    def fg(x):
        L = np.zeros((n, n))
        L[il] = x
        X = L @ L.T
        try:
            Xi = np.linalg.inv(X)
        except np.linalg.LinAlgError:
            return np.inf, np.zeros_like(x)
        Rc = A + (d[:, None] * Xi) * d[None, :]
        Ra = B + X
        f = np.sum(Rc**2) + np.sum(Ra**2)
        G = 2 * Ra - Xi @ ((d[:, None] * (2 * Rc)) * d[None, :]) @ Xi  # ∇_X E
        return f, (2 * G @ L)[il]  # ∇_L E = 2 tril(∇_X E L)

    x0 = np.linalg.cholesky(np.diag(d))[il]
    res = minimize(fg, x0, jac=True, method="L-BFGS-B", options={"gtol": 1e-10, "ftol": 1e-15, "maxiter": 1000})
    return float(res.fun * c * c)


def _time(f, repeat: int = 3) -> float:
    """Best wall time of `repeat` calls."""
    best = np.inf
    for _ in range(repeat):
        t = time.perf_counter()
        f()
        best = min(best, time.perf_counter() - t)
    return best


def _cpu(f, repeat: int = 3) -> float:
    """Mean process CPU time of `repeat` calls (robust on a shared, loaded machine)."""
    t = time.process_time()
    for _ in range(repeat):
        f()
    return (time.process_time() - t) / repeat


def run(seed: int = 0, n_max: int = N_MAX, paper_n_max: int = 3, verbose: bool = True) -> dict:
    K = realistic_K(seed)
    p = P_CONTEXT
    per_n, cpu_n, cpu_peer, per_n_peer, iters, starts, objective, peer_objective = ([] for _ in range(8))
    for n in range(n_max + 1):
        est = LatentGoalAnalysis(n_components=n)
        per_n.append(_time(lambda: est.fit(K, p)))
        cpu_n.append(_cpu(lambda: est.fit(K, p)))
        iters.append(int(est.n_iter_))
        starts.append(int(est.solution_["n_starts"]))
        objective.append(float(est.objective_))
        box = {}
        per_n_peer.append(_time(lambda: box.setdefault("E", scipy_peer(K, p, n)), repeat=1))
        cpu_peer.append(_cpu(lambda: scipy_peer(K, p, n), repeat=1))
        peer_objective.append(box["E"])
    paper = {}
    for n in range(1, paper_n_max + 1):
        est = LatentGoalAnalysis(n_components=n, solver="paper", max_iter=200_000)
        with warnings.catch_warnings():  # max_iter reached is reported below, not warned
            warnings.simplefilter("ignore", ConvergenceWarning)
            t = _time(lambda: est.fit(K, p), repeat=1)
        default = LatentGoalAnalysis(n_components=n, n_restarts=0).fit(K, p)
        paper[n] = {
            "seconds": t,
            "n_iter": int(est.n_iter_),
            "converged": bool(est.solution_["converged"]),
            "objective": float(est.objective_),
            "lbfgs_objective": float(default.objective_),
            "lbfgs_seconds": _time(lambda: LatentGoalAnalysis(n_components=n, n_restarts=0).fit(K, p)),
        }
    total, total_peer = float(np.sum(per_n)), float(np.sum(per_n_peer))
    cpu_total, cpu_total_peer = float(np.sum(cpu_n)), float(np.sum(cpu_peer))
    out = {
        "p_context": p,
        "m_action": M_ACTION,
        "n": list(range(n_max + 1)),
        "seconds": per_n,
        "total_seconds": total,
        "cpu_seconds": cpu_n,
        "cpu_total_seconds": cpu_total,
        "scipy_peer_cpu_total_seconds": cpu_total_peer,
        "cpu_speedup_vs_scipy": cpu_total_peer / cpu_total,
        "iterations": iters,
        "starts": starts,
        "objective": objective,
        "scipy_peer_seconds": per_n_peer,
        "scipy_peer_total_seconds": total_peer,
        "scipy_peer_objective": peer_objective,
        "speedup_vs_scipy": total_peer / total,
        "paper_solver": paper,
    }
    if verbose:
        print(f"LGA on K of R6B size (p'={p}, m'={M_ACTION}); times are the best of 3 fits")
        print(
            f"{'n':>3} {'wall [ms]':>10} {'cpu [ms]':>9} {'iters':>6} {'starts':>6} {'E':>12} "
            f"{'scipy wall':>11} {'scipy cpu':>10} {'E scipy':>12}"
        )
        for n in range(n_max + 1):
            print(
                f"{n:>3} {1e3 * per_n[n]:>10.2f} {1e3 * cpu_n[n]:>9.2f} {iters[n]:>6} {starts[n]:>6} "
                f"{objective[n]:>12.6g} {1e3 * per_n_peer[n]:>11.2f} {1e3 * cpu_peer[n]:>10.2f} "
                f"{peer_objective[n]:>12.6g}"
            )
        print(
            f"all n <= {n_max}: lga_cpp wall {total:.3f} s (cpu {cpu_total:.3f} s), scipy peer wall "
            f"{total_peer:.3f} s (cpu {cpu_total_peer:.3f} s); ratio scipy/lga_cpp wall "
            f"{total_peer / total:.1f}, cpu {cpu_total_peer / cpu_total:.1f}"
        )
        for n, r in paper.items():
            print(
                f"paper solver n={n}: {r['seconds']:.3f} s, {r['n_iter']} iterations, converged={r['converged']}, "
                f"E={r['objective']:.8g} vs lbfgs E={r['lbfgs_objective']:.8g} in {1e3 * r['lbfgs_seconds']:.2f} ms "
                f"(ratio {r['seconds'] / r['lbfgs_seconds']:.0f})"
            )
    return out


if __name__ == "__main__":
    run()
