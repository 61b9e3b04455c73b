"""Benchmark of the R6B reader: lines/s of the C++ reader (one thread) on a simulated full day,
plain and gzip, next to a plain-Python parser (str.split loop) on a subsample, as a ratio.

    PYTHONPATH=python python3 bench/bench_r6b_reader.py [--events 1607525] [--dir DIR] [--py-lines 200000]

Target: >= 1M lines/s on plain text.
"""

from __future__ import annotations

import argparse
import itertools
import os
import tempfile
import time

import numpy as np

from lga_cpp import R6BReader
from lga_cpp.recommend.simulator import simulate_r6b


def python_parse(path: str, max_lines: int) -> int:
    """The obvious pure-Python parser (same output arrays as the C++ reader, no validation extras)."""
    art: dict[str, int] = {}
    ts, shown, clicks, findptr, find, pindptr, pind = [], [], [], [0], [], [0], []
    with open(path) as f:
        for line in itertools.islice(f, max_lines):
            tok = line.split()
            ts.append(int(tok[0]))
            shown.append(art.setdefault(tok[1], len(art)))
            clicks.append(int(tok[2]))
            if tok[3] != "|user":
                raise ValueError("bad line")
            i = 4
            while i < len(tok) and not tok[i].startswith("|"):
                find.append(int(tok[i]) - 1)
                i += 1
            findptr.append(len(find))
            for t in tok[i:]:
                pind.append(art.setdefault(t[1:], len(art)))
            pindptr.append(len(pind))
    np.asarray(ts), np.asarray(find), np.asarray(pind)
    return len(ts)


def cpp_rate(path: str, repeats: int = 3) -> tuple[float, int, float]:
    best = float("inf")
    n = 0
    for _ in range(repeats):
        t0 = time.perf_counter()
        r = R6BReader(path, batch_size=200_000)
        n = sum(len(b) for b in r)
        best = min(best, time.perf_counter() - t0)
    return n / best, n, best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--events", type=int, default=1_607_525)
    ap.add_argument("--dir", default=None, help="where to write the simulated day (default: a temp dir)")
    ap.add_argument("--py-lines", type=int, default=200_000)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory(dir=args.dir) as d:
        plain, gz = os.path.join(d, "day.txt"), os.path.join(d, "day.txt.gz")
        t0 = time.perf_counter()
        simulate_r6b(plain, n_events=args.events, seed=args.seed)
        t_sim = time.perf_counter() - t0
        t0 = time.perf_counter()
        simulate_r6b(gz, n_events=args.events, seed=args.seed)
        t_sim_gz = time.perf_counter() - t0
        print(
            f"simulate_r6b {args.events} events: plain {t_sim:.1f} s ({os.path.getsize(plain) / 1e6:.0f} MB), "
            f"gz {t_sim_gz:.1f} s ({os.path.getsize(gz) / 1e6:.0f} MB)"
        )
        rate_p, n, tp = cpp_rate(plain)
        rate_g, _, tg = cpp_rate(gz)
        t0 = time.perf_counter()
        m = python_parse(plain, args.py_lines)
        rate_py = m / (time.perf_counter() - t0)
        print(
            f"C++ reader, plain : {rate_p / 1e6:6.2f} M lines/s ({n} lines in {tp:.2f} s)  target >= 1.00: "
            f"{'met' if rate_p >= 1e6 else 'MISSED'}"
        )
        print(f"C++ reader, gzip  : {rate_g / 1e6:6.2f} M lines/s ({n} lines in {tg:.2f} s)")
        print(f"Python str.split  : {rate_py / 1e6:6.2f} M lines/s ({m} lines)")
        print(f"ratio C++/Python  : plain {rate_p / rate_py:.1f}x, gzip {rate_g / rate_py:.1f}x")


if __name__ == "__main__":
    main()
