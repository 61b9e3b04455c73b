"""Greedy policy of an affine score over R6B-like visits: lga_cpp's C++ loop (recommend_linear,
no N×m matrix) against the NumPy/SciPy way (sparse ψc @ W + bias, mask the articles outside the
pool, argmax). Prints visits/s of both and the ratio, measured in the same run.

    PYTHONPATH=python python3 bench/bench_recommend.py --visits 500000
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np
import scipy.sparse as sp

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))

from lga_cpp import _core


def numpy_policy(X, W, b, pools):
    S = np.asarray(X @ W) + b
    S[pools.toarray() == 0] = -np.inf  # only the pool's articles
    return np.argmax(S, axis=1)  # ties: the lowest index, as the C++ loop


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--visits", type=int, default=500_000)
    ap.add_argument("--features", type=int, default=136)
    ap.add_argument("--articles", type=int, default=49)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    rng = np.random.default_rng(0)
    n, p, m = args.visits, args.features, args.articles
    nnz = rng.integers(1, 20, size=n)
    indptr = np.concatenate([[0], np.cumsum(nnz)]).astype(np.int64)
    indices = np.concatenate([np.sort(rng.choice(p, size=k, replace=False)) for k in nnz]).astype(np.int64)
    X = sp.csr_matrix((np.ones(indices.size), indices, indptr), shape=(n, p))
    psz = rng.integers(20, 31, size=n)
    pptr = np.concatenate([[0], np.cumsum(psz)]).astype(np.int64)
    pidx = np.concatenate([rng.choice(m, size=k, replace=False) for k in psz]).astype(np.int64)
    pools = sp.csr_matrix((np.ones(pidx.size), pidx, pptr), shape=(n, m))
    W, b = rng.normal(size=(p, m)), rng.normal(size=m)

    def best(f):
        ts = []
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            out = f()
            ts.append(time.perf_counter() - t0)
        return min(ts), out

    t_cpp, a = best(lambda: _core.recommend_linear(indptr, indices, np.empty(0), W, b, pptr, pidx))
    t_np, c = best(lambda: numpy_policy(X, W, b, pools))
    assert np.array_equal(a, c), "the two policies disagree"
    print(f"{n} visits, {p} features, {m} articles, pools of 20-30")
    print(f"lga_cpp recommend_linear: {t_cpp:.3f} s ({n / t_cpp:,.0f} visits/s)")
    print(f"numpy/scipy dense scores: {t_np:.3f} s ({n / t_np:,.0f} visits/s)")
    print(f"ratio numpy / lga_cpp = {t_np / t_cpp:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
