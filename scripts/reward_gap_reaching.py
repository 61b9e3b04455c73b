"""Is the saliency reward flat where reaching fails? Continue each trial of a reaching run from its
newest checkpoint for one epoch (nothing is written back) and, per object-angle sector, compare the
reward of the noise-free reach g(ĥ(c)) with the best reward the arm could get with its hand on the
object: the best of the random postures (from a fixed pool of --pool postures uniform in the joint
limits) whose hand lies within 0.05 of o. Also reports hand contact and the share of reaches that
touch the object with the arm but not the hand ("arm only").

Usage: python3 scripts/reward_gap_reaching.py OUT_DIR [OUT_DIR ...] [--per-sector 40] [--pool 200000]
(OUT_DIR is the --out of `lga reach ... --checkpoint-every K`: OUT_DIR/checkpoints/seed-*/).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from lga_cpp import SaliencyReward
from lga_cpp.reaching.diagnostics import continue_trial, evenly_spaced, random_postures
from lga_cpp.reaching.metrics import object_sectors

N_SECTORS = 6


def reward_gap(trial_dir: Path, pool_q: np.ndarray, pool_hand: np.ndarray, per_sector: int) -> list[dict]:
    exp, (rec,), _ = continue_trial(trial_dir)
    sal = SaliencyReward(normaliser=exp.params.reward_normaliser, sigma=exp.params.saliency_sigma)
    o, q0 = rec["object"], rec["inverse_action"]
    hc, ac = rec["hand_contact"] > 0, rec["arm_contact"] > 0
    sector = object_sectors(o, N_SECTORS)
    rows = []
    for k in range(N_SECTORS):
        members = np.flatnonzero(sector == k)
        if len(members) == 0:
            continue
        idx = evenly_spaced(members, per_sector)
        r_reach = sal.rewards(q0[idx], o[idx])
        best = np.full(len(idx), np.nan)
        for j, i in enumerate(idx):
            near = np.flatnonzero(np.linalg.norm(pool_hand - o[i], axis=1) < 0.05)
            if len(near):
                best[j] = sal.rewards(pool_q[near], np.repeat(o[i][None], len(near), axis=0)).max()
        rows.append(
            {
                "sector": k,
                "n": len(idx),
                "hand": hc[idx].mean(),
                "arm_only": (ac & ~hc)[idx].mean(),
                "r_reach": r_reach.mean(),
                "gap": np.nanmean(best - r_reach),
            }
        )
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("out", type=Path, nargs="+")
    ap.add_argument("--per-sector", type=int, default=40, help="reaches per sector (evenly spaced in the epoch)")
    ap.add_argument("--pool", type=int, default=200_000, help="random postures to search for hand-on-object")
    args = ap.parse_args(argv)
    pool_q, pool_hand = random_postures(args.pool)
    width = 180 // N_SECTORS
    for out in args.out:
        for trial in sorted((out / "checkpoints").glob("seed-*")):
            try:
                rows = reward_gap(trial, pool_q, pool_hand, args.per_sector)
            except ValueError as exc:  # no valid checkpoint
                raise SystemExit(str(exc)) from None
            print(f"{trial.name}: reward of the noise-free reach and the best hand-on-object reward minus it")
            print("   object angle   reaches  hand contact  arm only  reward(reach)  best - reward(reach)")
            for r in rows:
                lo = r["sector"] * width
                print(
                    f"   {lo:4d}-{lo + width:3d} deg   {r['n']:7d}  {r['hand']:12.2f}  {r['arm_only']:8.2f}"
                    f"  {r['r_reach']:13.3f}  {r['gap']:19.3f}"
                )
    return 0


if __name__ == "__main__":
    sys.exit(main())
