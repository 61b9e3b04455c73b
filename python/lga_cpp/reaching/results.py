"""Merging the results of several `lga reach` runs of one configuration (trials split over
invocations, e.g. seeds 0-1 and 2-4) and the per-trial markdown table of a results dict.

A trial is a function of its seed and config (and --resume continues bit-identically), so how the
trials were split over invocations does not change them; the configs must be equal and the seeds
distinct, else merge() raises ValueError naming the file. A field that a results.json of an older
version lacks (added later, such as gb_replay_passes) counts with the value that version ran with,
the field's default (a field is only ever added with the old behaviour as its default). The timings
of every input are kept under "runs".
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .config import with_added_fields
from .metrics import METRIC_KEYS

__all__ = ["merge_results", "summarise_trial", "trial_table"]


def _first_epoch_above(epochs: list, key: str, level: float):
    for e in epochs:
        if e[key] > level:
            return e["epoch"]
    return None


def summarise_trial(trial: dict) -> dict:
    """Final values (mean over the last min(10, epochs) epochs and the last epoch) and the first
    epochs at which hand contact exceeded 50% and 90% (arm contact likewise)."""
    ep = trial["epochs"]
    tail = ep[-min(10, len(ep)) :]
    keys = METRIC_KEYS
    return {
        "seed": trial["seed"],
        "epochs": len(ep),
        "final": {k: ep[-1][k] for k in keys} | {"models": ep[-1]["models"]},
        "last10_mean": {k: float(np.mean([e[k] for e in tail])) for k in keys},
        "hand_contact_first_above_50": _first_epoch_above(ep, "hand_contact", 0.5),
        "hand_contact_first_above_90": _first_epoch_above(ep, "hand_contact", 0.9),
        "arm_contact_first_above_50": _first_epoch_above(ep, "arm_contact", 0.5),
        "arm_contact_first_above_90": _first_epoch_above(ep, "arm_contact", 0.9),
        "wall_s": trial.get("timings", {}).get("wall_s"),
    }


def merge_results(paths: list) -> dict:
    if not paths:
        raise ValueError("merge_results needs at least one results.json")
    runs = [json.loads(Path(p).read_text()) for p in paths]
    for r in runs:
        r["config"] = with_added_fields(r["config"])
    config = dict(runs[0]["config"])
    config.pop("trials", None)
    trials, seeds, meta = [], set(), []
    for p, r in zip(paths, runs):
        c = dict(r["config"])
        c.pop("trials", None)
        if c != config:
            diff = sorted(k for k in set(c) | set(config) if c.get(k) != config.get(k))
            raise ValueError(f"{p}: another configuration than {paths[0]} (fields {diff})")
        for t in r["trials"]:
            if t["seed"] in seeds:
                raise ValueError(f"{p}: seed {t['seed']} appears twice")
            seeds.add(t["seed"])
            trials.append(t)
        meta.append(
            {
                "file": str(p),
                "seeds": [t["seed"] for t in r["trials"]],
                "timings": r["timings"],
                "versions": r["versions"],
            }
        )
    trials.sort(key=lambda t: t["seed"])
    config["trials"] = len(trials)
    return {
        "experiment": "reaching",
        "config": config,
        "seed": trials[0]["seed"],
        "runs": meta,
        "versions": runs[0]["versions"],
        "summary": [summarise_trial(t) for t in trials],
        "trials": trials,
    }


def trial_table(data: dict) -> str:
    head = (
        "| seed | epochs | self NRMSE | goal NRMSE | hand contact | arm contact | last-10 mean hand / self / goal "
        "| hand >50% @ | hand >90% @ | arm >50% @ | arm >90% @ | models h/f/ec/ea/g |"
    )
    lines = [head, "|" + "---|" * 12]
    for s in data["summary"]:
        f, l10, m = s["final"], s["last10_mean"], s["final"]["models"]
        lines.append(
            f"| {s['seed']} | {s['epochs']} | {f['self_nrmse']:.3f} | {f['goal_nrmse']:.3f} | "
            f"{f['hand_contact']:.3f} | {f['arm_contact']:.3f} | {l10['hand_contact']:.3f} / "
            f"{l10['self_nrmse']:.3f} / {l10['goal_nrmse']:.3f} | {s['hand_contact_first_above_50']} | "
            f"{s['hand_contact_first_above_90']} | {s['arm_contact_first_above_50']} | "
            f"{s['arm_contact_first_above_90']} | {m['h']}/{m['f']}/{m['ec']}/{m['ea']}/{m['g']} |"
        )
    return "\n".join(lines) + "\n"
