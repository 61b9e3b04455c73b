"""Diagnostic figures of a reaching run (lga_cpp.reaching.diagnostics): the reward landscape at the
worst- and best-reached object of an epoch, the goal detection and the noise-free reach against the
object, and the model counts. The trial (--seed) continues from its newest checkpoint for one epoch
(nothing is written back); the model counts come from OUT_DIR/results.json, else the checkpoints.

Usage: python3 scripts/plot_reaching_diagnostics.py OUT_DIR [--seed 0] [--fig-dir OUT_DIR]
           [--postures 100000]
Writes FIG_DIR/fig_reward_landscape_seed-S.png, fig_goal_map_seed-S.png, fig_model_counts.png.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from lga_cpp.reaching.checkpoint import latest_checkpoint
from lga_cpp.reaching.diagnostics import continue_trial, plot_goal_map, plot_model_counts, plot_reward_landscape


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("out", type=Path)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--fig-dir", type=Path, default=None)
    ap.add_argument("--postures", type=int, default=100_000, help="random postures of the reward landscape")
    args = ap.parse_args(argv)
    fig_dir = args.fig_dir or args.out
    fig_dir.mkdir(parents=True, exist_ok=True)
    try:
        exp, (rec,), _ = continue_trial(args.out / "checkpoints" / f"seed-{args.seed}")
    except ValueError as exc:  # no valid checkpoint
        raise SystemExit(str(exc)) from None
    tag = f"seed {args.seed}, epoch {rec['epoch']}"
    paths = [
        plot_reward_landscape(
            rec,
            fig_dir / f"fig_reward_landscape_seed-{args.seed}.png",
            exp.params.reward_normaliser,
            exp.params.saliency_sigma,
            n_postures=args.postures,
            title=f"reward landscape, {tag}",
        ),
        plot_goal_map(rec, fig_dir / f"fig_goal_map_seed-{args.seed}.png", title=tag),
    ]
    res = args.out / "results.json"
    if res.exists():
        data = json.loads(res.read_text())
    else:
        trials = []
        for d in sorted((args.out / "checkpoints").glob("seed-*")):
            c, _ = latest_checkpoint(d)
            if c is not None:
                trials.append({"seed": c.meta["seed"], "epochs": c.meta["epochs"]})
        data = {"config": {"epoch_samples": exp.params.epoch_samples}, "trials": trials}
    paths.append(plot_model_counts(data, fig_dir / "fig_model_counts.png"))
    for p in paths:
        print(p)
    return 0


if __name__ == "__main__":
    sys.exit(main())
