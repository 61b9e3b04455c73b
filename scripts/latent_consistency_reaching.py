"""Where reaching misses: is it g's fault or the learned model's? Continue each trial of a reaching
run from its newest checkpoint for one epoch (nothing is written back) and, per object-angle sector,
report for evenly spaced contexts c of that epoch
  d_inv  = ‖f̂(g(ĥ(c))) − ĥ(c)‖: how far g misses the learned goal by the learned self-detection;
  d_true = min ‖f̂(a) − ĥ(c)‖ over the random postures a (a fixed pool of --pool postures uniform in
           the joint limits) whose hand lies within 0.05 of the object: how far the learned model
           puts a true reach from the learned goal;
  d_any  = the same minimum over the whole pool (is the goal inside f̂'s image at all?),
all in latent units, beside the latent spread √(mean ‖ĥ(c) − mean‖²). Small d_true with large d_inv:
g fails to invert a consistent model; large d_true: ĥ and f̂ disagree there.

Usage: python3 scripts/latent_consistency_reaching.py OUT_DIR [OUT_DIR ...] [--per-sector 60] [--pool 200000]
(OUT_DIR is the --out of `lga reach ... --checkpoint-every K`: OUT_DIR/checkpoints/seed-*/).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from lga_cpp.reaching.diagnostics import continue_trial, evenly_spaced, random_postures
from lga_cpp.reaching.metrics import object_sectors

N_SECTORS = 6


def consistency(trial_dir: Path, pool_q: np.ndarray, pool_hand: np.ndarray, per_sector: int) -> tuple:
    exp, (rec,), ck = continue_trial(trial_dir)
    goal, o = rec["goal"], rec["object"]
    x_inv = exp.lga.outcomes(rec["inverse_action"])  # f̂(g(ĥ(c)))
    x_pool = exp.lga.outcomes(pool_q)  # f̂(a) over the pool
    spread = float(np.sqrt(((goal - goal.mean(0)) ** 2).sum(1).mean()))
    sector = object_sectors(o, N_SECTORS)
    rows = []
    for k in range(N_SECTORS):
        members = np.flatnonzero(sector == k)
        if len(members) == 0:
            continue
        idx = evenly_spaced(members, per_sector)
        d_true, d_any = [], []
        for i in idx:
            dist = np.linalg.norm(x_pool - goal[i], axis=1)
            near = np.linalg.norm(pool_hand - o[i], axis=1) < 0.05
            d_true.append(dist[near].min() if near.any() else np.nan)
            d_any.append(dist.min())
        rows.append(
            {
                "sector": k,
                "n": len(idx),
                "d_inv": float(np.linalg.norm(x_inv[idx] - goal[idx], axis=1).mean()),
                "d_true": float(np.nanmean(d_true)),
                "d_any": float(np.mean(d_any)),
                "hand": float(rec["hand_contact"][idx].mean()),
            }
        )
    return ck.epoch, spread, rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("out", type=Path, nargs="+")
    ap.add_argument("--per-sector", type=int, default=60, help="contexts per sector (evenly spaced in the epoch)")
    ap.add_argument("--pool", type=int, default=200_000, help="random postures")
    args = ap.parse_args(argv)
    if args.per_sector < 1 or args.pool < 1:
        ap.error("--per-sector and --pool must be >= 1")
    pool_q, pool_hand = random_postures(args.pool)
    width = 180 // N_SECTORS
    for out in args.out:
        trials = sorted((out / "checkpoints").glob("seed-*"))
        if not trials:
            raise SystemExit(f"{out}: no checkpoints/seed-*/ (run lga reach with --checkpoint-every)")
        for trial in trials:
            try:
                epoch, spread, rows = consistency(trial, pool_q, pool_hand, args.per_sector)
            except ValueError as exc:  # no valid checkpoint
                raise SystemExit(str(exc)) from None
            print(f"{trial.name}: epoch {epoch + 1}, latent spread {spread:.3f}")
            print("   object angle  contexts  hand contact   d_inv  d_true   d_any")
            for r in rows:
                lo = r["sector"] * width
                print(
                    f"   {lo:4d}-{lo + width:3d} deg  {r['n']:8d}  {r['hand']:12.2f}  {r['d_inv']:6.3f}"
                    f"  {r['d_true']:6.3f}  {r['d_any']:6.3f}"
                )
    return 0


if __name__ == "__main__":
    sys.exit(main())
