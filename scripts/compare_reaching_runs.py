"""A variant of the reaching run against a reference run, trial by trial, at the variant's last epoch.

For every seed of each variant OUT_DIR, the epoch records come from OUT_DIR/results.json if the run
finished, else from its newest checkpoint (a run stopped early); the mean over the --window epochs
ending at the variant's last epoch of hand contact, self NRMSE and goal NRMSE is printed beside the
reference's mean over the same epochs (a results.json, by default the committed reproduction).

Usage: python3 scripts/compare_reaching_runs.py OUT_DIR [OUT_DIR ...]
           [--reference docs/results/reaching/reference/results.json] [--window 20]
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from lga_cpp.reaching.checkpoint import latest_checkpoint

KEYS = ("hand_contact", "self_nrmse", "goal_nrmse")


def trial_epochs(out_dir: Path) -> dict:
    """seed -> epoch records of a run directory (results.json, else the newest checkpoints)."""
    res = out_dir / "results.json"
    if res.exists():
        return {t["seed"]: t["epochs"] for t in json.loads(res.read_text())["trials"]}
    runs = {}
    for d in sorted((out_dir / "checkpoints").glob("seed-*")):
        ck, _ = latest_checkpoint(d)
        if ck is not None:
            runs[int(ck.meta["seed"])] = ck.meta["epochs"]
    if not runs:
        raise SystemExit(f"{out_dir}: neither results.json nor checkpoints/seed-*/ with a valid checkpoint")
    return runs


def window_mean(epochs: list, last: int, window: int) -> tuple:
    w = [e for e in epochs if last - window < e["epoch"] <= last]
    return tuple(float(np.mean([e[k] for e in w])) for k in KEYS)


def main(argv: list | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out_dirs", nargs="+", type=Path)
    ap.add_argument("--reference", type=Path, default=Path("docs/results/reaching/reference/results.json"))
    ap.add_argument("--window", type=int, default=20)
    args = ap.parse_args(argv)
    if args.window < 1:
        ap.error(f"--window must be >= 1, got {args.window}")
    if args.reference.name != "results.json" or not args.reference.exists():
        ap.error(f"--reference must be an existing results.json, got {args.reference}")
    ref = trial_epochs(args.reference.parent)
    for d in args.out_dirs:
        print(f"{d} (reference {args.reference}; means over the last {args.window} epochs)")
        print("   seed  epoch   hand contact   self NRMSE    goal NRMSE   (reference in brackets)")
        for seed, epochs in sorted(trial_epochs(d).items()):
            last = epochs[-1]["epoch"]
            v = window_mean(epochs, last, args.window)
            r = window_mean(ref[seed], last, args.window) if seed in ref else (float("nan"),) * 3
            print(f"   {seed:4d}  {last:5d}   " + "   ".join(f"{a:.3f} ({b:.3f})" for a, b in zip(v, r)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
