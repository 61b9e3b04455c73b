"""Why does hand contact stay below 100%? Continue each trial of a reaching run from its newest
checkpoint for a few epochs (nothing is written back) and report where reaching fails:

  * hand contact of the noise-free g(ĥ(c)) and the mean distance ‖hand(g(ĥ(c))) − o‖ per
    object-angle sector (lga_cpp.reaching.metrics.contact_by_sector) and per object radius;
  * per sector also the residuals of the epochs' best linear fits (the NRMSE fits of the spec):
    goal detection ‖L(x̂*) − o‖ and self detection ‖L_f(x̂) − x‖ (x̂ = f̂(a_t) of the executed
    action, x its true hand position): which of the two representations is off where reaching fails;
  * the goal-detection NRMSE of those epochs, and how much of x̂* = ĥ(c) the previous hand
    position x_{t−1} explains (NRMSE of the best linear fit from x_{t−1} alone, from o alone).

Usage: python3 scripts/diagnose_reaching.py OUT_DIR [--epochs 5]
(OUT_DIR is the --out of `lga reach ... --checkpoint-every K`: OUT_DIR/checkpoints/seed-*/).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from lga_cpp import _core
from lga_cpp.reaching.checkpoint import latest_checkpoint
from lga_cpp.reaching.metrics import contact_by_sector, linear_fit_nrmse


def diagnose(trial_dir: Path, epochs: int) -> None:
    ck, rejected = latest_checkpoint(trial_dir)
    if ck is None:
        print(f"{trial_dir}: no valid checkpoint ({rejected})")
        return
    exp = _core.ReachingExperiment.from_bytes(ck.state)
    recs = [exp.run_epoch() for _ in range(epochs)]
    cat = lambda k: np.concatenate([r[k] for r in recs])  # noqa: E731
    o, hc, ih, c, goal = cat("object"), cat("hand_contact"), cat("inverse_hand"), cat("context"), cat("goal")
    outcome, hand = cat("outcome"), cat("hand")

    def residuals(internal, actual):  # ‖L(internal) − actual‖ of the best affine fit L
        A = np.c_[internal, np.ones(len(internal))]
        return np.linalg.norm(A @ np.linalg.lstsq(A, actual, rcond=None)[0] - actual, axis=1)

    goal_res, self_res = residuals(goal, o), residuals(outcome, hand)
    print(f"{trial_dir.name}: epochs {ck.epoch + 1}-{ck.epoch + epochs}, hand contact {hc.mean():.3f}, "
          f"goal NRMSE from o {linear_fit_nrmse(goal, o):.3f}, from x_(t-1) alone {linear_fit_nrmse(goal, c[:, 2:4]):.3f}"
          f" (x_(t-1) -> o NRMSE {linear_fit_nrmse(c[:, 2:4], o):.3f}); models {exp.model_counts()}")
    print("   object angle   samples  hand contact  |hand(g(h(c))) - o|  goal |L(x*) - o|  self |L_f(x^) - x|")
    edges = np.linspace(0.0, 180.0, 7)  # the sectors of contact_by_sector(n_sectors=6)
    sector = np.clip(np.searchsorted(edges, np.degrees(np.arctan2(o[:, 1], o[:, 0])), side="right") - 1, 0, 5)
    for k, r in enumerate(contact_by_sector(o, hc, ih, n_sectors=6)):
        m = sector == k
        print(f"   {r['from_deg']:5.0f}-{r['to_deg']:3.0f} deg  {r['n']:8d}  {r['hand_contact']:12.3f}  {r['hand_error']:18.3f}"
              f"  {goal_res[m].mean():16.3f}  {self_res[m].mean():18.3f}")
    rad = np.hypot(o[:, 0], o[:, 1])
    print("   object radius  samples  hand contact  mean |hand(g(h(c)))|")
    for lo in np.arange(0.4, 0.9, 0.1):
        m = (rad >= lo) & (rad < lo + 0.1)
        if m.any():
            print(f"   {lo:.1f}-{lo + 0.1:.1f}        {m.sum():8d}  {hc[m].mean():12.3f}  {np.linalg.norm(ih[m], axis=1).mean():10.3f}"
                  f" (|o| {rad[m].mean():.3f})")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("out", type=Path, help="the --out directory of a checkpointed `lga reach` run")
    ap.add_argument("--epochs", type=int, default=5, help="epochs to continue each trial for (default 5)")
    args = ap.parse_args(argv)
    if args.epochs < 1:
        ap.error(f"--epochs must be >= 1, got {args.epochs}")
    trials = sorted((args.out / "checkpoints").glob("seed-*"))
    if not trials:
        print(f"no checkpoints under {args.out / 'checkpoints'}", file=sys.stderr)
        return 2
    for t in trials:
        diagnose(t, args.epochs)
    return 0


if __name__ == "__main__":
    sys.exit(main())
