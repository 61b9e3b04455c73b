"""CPU per reaching epoch of two builds of lga_cpp, measured in alternation on the same checkpoint.

Speed changes of the C++ core are checked with this: both builds continue the same checkpoint (a
trial directory of `lga reach --checkpoint-every K`) for --epochs epochs, in alternating
subprocesses (--rounds times each, so a shared machine's slow phases hit both alike), and the script
prints each build's CPU seconds per epoch (median), the median of the paired ratios, and whether the
two builds' states after those epochs are bit-identical (the SHA-256 digest of
bench/bench_reaching_epoch.py).
Usage: python3 bench/compare_builds.py CHECKPOINT_DIR PYTHONPATH_A PYTHONPATH_B [--epochs 2] [--rounds 5]
(PYTHONPATH_X: a directory holding an lga_cpp package, e.g. a copy of python/ of another commit.)
"""

from __future__ import annotations

import argparse
import os
import re
import statistics
import subprocess
import sys
from pathlib import Path

BENCH = Path(__file__).with_name("bench_reaching_epoch.py")
LINE = re.compile(r"([0-9.]+) s CPU per epoch over \d+ epochs; state digest ([0-9a-f]+)")


def run(path: str, ckdir: str, epochs: int) -> tuple[float, str]:
    env = dict(os.environ, PYTHONPATH=path)
    out = subprocess.run(
        [sys.executable, str(BENCH), ckdir, "--epochs", str(epochs)],
        env=env,
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    m = LINE.search(out)
    if m is None:
        raise SystemExit(f"unexpected output of {BENCH.name} with PYTHONPATH={path}:\n{out}")
    return float(m.group(1)), m.group(2)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("ckdir")
    ap.add_argument("a", help="PYTHONPATH of build A (the reference)")
    ap.add_argument("b", help="PYTHONPATH of build B")
    ap.add_argument("--epochs", type=int, default=2)
    ap.add_argument("--rounds", type=int, default=5)
    args = ap.parse_args()
    ta, tb, da, db = [], [], set(), set()
    for _ in range(args.rounds):
        t, d = run(args.a, args.ckdir, args.epochs)
        ta.append(t)
        da.add(d)
        t, d = run(args.b, args.ckdir, args.epochs)
        tb.append(t)
        db.add(d)
    ratios = [x / y for x, y in zip(ta, tb)]
    print(f"A {args.a}: {statistics.median(ta):.3f} s CPU per epoch (median of {ta})")
    print(f"B {args.b}: {statistics.median(tb):.3f} s CPU per epoch (median of {tb})")
    print(f"A / B paired ratio, median: {statistics.median(ratios):.2f} (B is that many times faster)")
    same = len(da) == 1 and da == db
    print(f"states after {args.epochs} epochs bit-identical: {same} (A {sorted(da)}, B {sorted(db)})")


if __name__ == "__main__":
    main()
