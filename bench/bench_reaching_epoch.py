"""Wall/CPU time of real epochs of the reaching experiment, continued from a checkpoint of a run.

Loads the newest checkpoint in DIR (a trial directory of `lga reach --checkpoint-every K`, e.g.
out/reach_full/checkpoints/seed-0), runs --epochs epochs from it and prints the CPU seconds per epoch
(time.process_time: the machine may be shared) and the model counts, plus a SHA-256 of the state
after those epochs. Two builds of lga_cpp give the same digest iff they continue the run
bit-identically (how a speed-up of the hot path is checked not to change results).
Usage: python3 bench/bench_reaching_epoch.py DIR [--epochs 3]
"""

from __future__ import annotations

import argparse
import hashlib
import time

import lga_cpp
from lga_cpp import _core
from lga_cpp.reaching.checkpoint import latest_checkpoint


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("dir", help="a trial's checkpoint directory")
    ap.add_argument("--epochs", type=int, default=3)
    args = ap.parse_args()
    ck, rejected = latest_checkpoint(args.dir)
    if ck is None:
        raise SystemExit(f"no valid checkpoint in {args.dir} ({rejected})")
    exp = _core.ReachingExperiment.from_bytes(ck.state)
    counts = exp.model_counts()
    t0 = time.process_time()
    for _ in range(args.epochs):
        exp.run_epoch()
    cpu = (time.process_time() - t0) / args.epochs
    digest = hashlib.sha256(exp.save()).hexdigest()[:16]
    print(
        f"lga_cpp {lga_cpp.__file__}: from epoch {ck.epoch} models {counts}: "
        f"{cpu:.3f} s CPU per epoch over {args.epochs} epochs; state digest {digest}"
    )


if __name__ == "__main__":
    main()
