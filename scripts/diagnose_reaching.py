"""Why does hand contact stay below 100%? Continue each trial of a reaching run from its newest
checkpoint for a few epochs (nothing is written back) and report where reaching fails:

  * hand contact of the noise-free g(ĥ(c)) and the mean distance ‖hand(g(ĥ(c))) − o‖ per
    object-angle sector (lga_cpp.reaching.metrics.contact_by_sector) and per object radius;
  * per sector also the residuals of the epochs' best linear fits (the NRMSE fits of docs/design/reaching.md §7):
    goal detection ‖L(x̂*) − o‖ and self detection ‖L_f(x̂) − x‖ (x̂ = f̂(a_t) of the executed
    action, x its true hand position): which of the two representations is off where reaching fails;
  * the goal-detection NRMSE of those epochs, and how much of x̂* = ĥ(c) the previous hand
    position x_{t−1} explains (NRMSE of the best linear fit from x_{t−1} alone, from o alone).

Usage: python3 scripts/diagnose_reaching.py OUT_DIR [OUT_DIR ...] [--epochs 5] [--plot FILE.png]
(--plot: hand contact and the two residuals against the object angle, one line per trial.)
(OUT_DIR is the --out of `lga reach ... --checkpoint-every K`: OUT_DIR/checkpoints/seed-*/).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from lga_cpp.reaching.diagnostics import continue_trial
from lga_cpp.reaching.metrics import contact_by_sector, linear_fit_nrmse, linear_fit_residuals, object_sectors


def diagnose(trial_dir: Path, epochs: int):
    """Print the tables of one trial; returns its sector rows with the residuals (or None)."""
    try:
        exp, recs, ck = continue_trial(trial_dir, epochs)
    except ValueError as exc:  # no valid checkpoint: say so, go on with the other trials
        print(exc)
        return None

    def cat(k):
        return np.concatenate([r[k] for r in recs])

    o, hc, ih, c, goal = cat("object"), cat("hand_contact"), cat("inverse_hand"), cat("context"), cat("goal")
    outcome, hand = cat("outcome"), cat("hand")
    goal_res, self_res = linear_fit_residuals(goal, o), linear_fit_residuals(outcome, hand)
    print(
        f"{trial_dir.name}: epochs {ck.epoch + 1}-{ck.epoch + epochs}, hand contact {hc.mean():.3f}, "
        f"goal NRMSE from o {linear_fit_nrmse(goal, o):.3f}, from x_(t-1) alone {linear_fit_nrmse(goal, c[:, 2:4]):.3f}"
        f" (x_(t-1) -> o NRMSE {linear_fit_nrmse(c[:, 2:4], o):.3f}); models {exp.model_counts()}"
    )
    print("   object angle   samples  hand contact  |hand(g(h(c))) - o|  goal |L(x*) - o|  self |L_f(x^) - x|")
    sector = object_sectors(o, 6)
    rows = contact_by_sector(o, hc, ih, n_sectors=6)
    for k, r in enumerate(rows):
        m = sector == k
        r["goal_residual"], r["self_residual"] = float(goal_res[m].mean()), float(self_res[m].mean())
        print(
            f"   {r['from_deg']:5.0f}-{r['to_deg']:3.0f} deg  {r['n']:8d}  {r['hand_contact']:12.3f}  {r['hand_error']:18.3f}"
            f"  {goal_res[m].mean():16.3f}  {self_res[m].mean():18.3f}"
        )
    rad = np.hypot(o[:, 0], o[:, 1])
    print("   object radius  samples  hand contact  mean |hand(g(h(c)))|")
    for lo in np.arange(0.4, 0.9, 0.1):
        m = (rad >= lo) & (rad < lo + 0.1)
        if m.any():
            print(
                f"   {lo:.1f}-{lo + 0.1:.1f}        {m.sum():8d}  {hc[m].mean():12.3f}  {np.linalg.norm(ih[m], axis=1).mean():10.3f}"
                f" (|o| {rad[m].mean():.3f})"
            )
    return {"trial": trial_dir.name, "epoch": ck.epoch, "rows": rows}


def plot(results: list, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8), constrained_layout=True)
    for res in results:
        mid = [0.5 * (r["from_deg"] + r["to_deg"]) for r in res["rows"]]
        axes[0].plot(mid, [r["hand_contact"] for r in res["rows"]], "-o", label=res["trial"])
        (line,) = axes[1].plot(mid, [r["self_residual"] for r in res["rows"]], "-o", label=f"{res['trial']} self")
        axes[1].plot(mid, [r["goal_residual"] for r in res["rows"]], "--", color=line.get_color(), alpha=0.6)
    axes[0].set_ylabel("hand contact of g(ĥ(c))")
    axes[1].set_ylabel("residual of the linear fit")
    axes[1].set_title("solid: self ‖L_f(x̂) − x‖,  dashed: goal ‖L(x̂*) − o‖", fontsize=10)
    axes[0].set_title("hand contact by object angle", fontsize=10)
    for ax in axes:
        ax.set_xlabel("object angle (degrees)")
        ax.set_xticks(range(0, 181, 30))
        ax.grid(alpha=0.3)
    axes[0].set_ylim(0, 1.05)
    axes[0].legend(fontsize=8)
    fig.suptitle(f"where reaching fails ({len(results)} trials, the epochs after {results[0]['epoch']})")
    fig.savefig(path, dpi=100)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("out", type=Path, nargs="+", help="--out directories of checkpointed `lga reach` runs")
    ap.add_argument("--plot", type=Path, default=None, help="write the sector curves of all trials to this PNG")
    ap.add_argument("--epochs", type=int, default=5, help="epochs to continue each trial for (default 5)")
    args = ap.parse_args(argv)
    if args.epochs < 1:
        ap.error(f"--epochs must be >= 1, got {args.epochs}")
    trials = [t for out in args.out for t in sorted((out / "checkpoints").glob("seed-*"))]
    if not trials:
        print(f"no checkpoints under {[str(o / 'checkpoints') for o in args.out]}", file=sys.stderr)
        return 2
    results = [r for r in (diagnose(t, args.epochs) for t in trials) if r is not None]
    if args.plot and results:
        plot(results, args.plot)
        print(f"wrote {args.plot}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
