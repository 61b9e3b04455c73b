"""A variant of the reaching run against a reference run, trial by trial (``lga reach-diagnose
--compare REFERENCE``).

For every seed of a run (:func:`epoch_records`: its results.json if it finished, else its newest
checkpoints), the mean over the ``window`` epochs ending at the run's last epoch of hand contact,
self NRMSE and goal NRMSE, beside the reference's mean over the same epochs.
"""

from __future__ import annotations

import warnings

import numpy as np

__all__ = ["COMPARED", "compare_runs", "format_compare", "window_mean"]

COMPARED = ("hand_contact", "self_nrmse", "goal_nrmse")


def window_mean(epochs: list, last: int, window: int) -> tuple:
    """Means of COMPARED over the epoch records with last − window < epoch ≤ last (NaN if none)."""
    w = [e for e in epochs if last - window < e["epoch"] <= last]
    with warnings.catch_warnings():  # no records in the window: NaN
        warnings.simplefilter("ignore", RuntimeWarning)
        return tuple(float(np.mean([e[k] for e in w])) for k in COMPARED)


def compare_runs(run: dict, reference: dict, window: int = 20) -> list[dict]:
    """``run`` and ``reference``: seed -> epoch records (:func:`epoch_records`). Per seed of the run
    in seed order: {"seed", "epoch" (its last), "run": window means, "reference": the reference's
    over the same epochs, NaN for a seed the reference lacks}."""
    if window < 1:
        raise ValueError(f"window must be >= 1, got {window}")
    rows = []
    for seed, epochs in sorted(run.items()):
        last = epochs[-1]["epoch"]
        ref = window_mean(reference[seed], last, window) if seed in reference else (float("nan"),) * len(COMPARED)
        rows.append({"seed": seed, "epoch": last, "run": window_mean(epochs, last, window), "reference": ref})
    return rows


def format_compare(run_dir, reference, window: int, rows: list) -> str:
    """The text of :func:`compare_runs` for the run ``run_dir`` against ``reference`` (names)."""
    lines = [
        f"{run_dir} (reference {reference}; means over the last {window} epochs)",
        "   seed  epoch   hand contact   self NRMSE    goal NRMSE   (reference in brackets)",
    ]
    for r in rows:
        lines.append(
            f"   {r['seed']:4d}  {r['epoch']:5d}   "
            + "   ".join(f"{a:.3f} ({b:.3f})" for a, b in zip(r["run"], r["reference"]))
        )
    return "\n".join(lines) + "\n"
