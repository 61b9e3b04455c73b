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
from .metrics import METRIC_KEYS, sector_minimum

__all__ = ["merge_results", "summarise_trial", "trial_table"]


def _first_epoch_above(epochs: list, key: str, level: float):
    for e in epochs:
        if e[key] > level:
            return e["epoch"]
    return None


def _pooled_sectors(epochs: list) -> dict:
    """Hand contact per object sector pooled over ``epochs`` (contacts / samples of each sector)
    and its minimum over the non-empty sectors; {} for epochs of a version without sectors."""
    if not epochs or "sector_samples" not in epochs[0]:
        return {}
    n = np.sum([e["sector_samples"] for e in epochs], axis=0)
    hits = np.sum([e["sector_hand_contacts"] for e in epochs], axis=0)
    rate = [float(h / k) if k else float("nan") for h, k in zip(hits, n)]
    return {
        "sector_hand_contact": rate,
        "sector_share": [float(k / n.sum()) for k in n],
        "hand_contact_sector_min": sector_minimum(n, hits),
    }


def summarise_trial(trial: dict) -> dict:
    """Final values (the last epoch; the means over the last min(10, epochs) and min(100, epochs)
    epochs) and the first epochs at which hand contact exceeded 50% and 90% (arm contact likewise).
    The ``last100`` block pools the per-sector hand contact over those epochs (the sector minimum
    there is of the pooled rates, not a mean of per-epoch minima)."""
    ep = trial["epochs"]
    tail = ep[-min(10, len(ep)) :]
    tail100 = ep[-min(100, len(ep)) :]
    keys = [k for k in METRIC_KEYS if k in ep[-1]]  # a results.json of an older version lacks some
    return {
        "seed": trial["seed"],
        "epochs": len(ep),
        "final": {k: ep[-1][k] for k in keys} | {"models": ep[-1]["models"]},
        "last10_mean": {k: float(np.mean([e[k] for e in tail])) for k in keys},
        "last100_mean": {k: float(np.mean([e[k] for e in tail100])) for k in keys},
        "last100": _pooled_sectors(tail100),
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


def _f(d: dict, key: str) -> str:
    v = d.get(key)
    return "–" if v is None or not np.isfinite(v) else f"{v:.3f}"


def trial_table(data: dict) -> str:
    """One row per trial: the last epoch (hand contact occupancy-weighted / sector minimum) and the
    last-100-epoch means (sector minimum of the pooled sector rates), the clipped share, and when
    contact passed 50% and 90%. "–": a metric the results' version did not record."""
    head = (
        "| seed | epochs | final hand / sector min | last-100 hand / sector min | last-100 self / goal NRMSE "
        "| last-100 self-PC1 / goal-PC1 NRMSE | last-100 arm contact | last-100 clipped "
        "| hand >50% @ | hand >90% @ | arm >50% @ | arm >90% @ | models h/f/ec/ea/g |"
    )
    lines = [head, "|" + "---|" * 13]
    for s in data["summary"]:
        f, m = s["final"], s["final"]["models"]
        l100 = s.get("last100_mean") or s["last10_mean"]
        pooled = s.get("last100") or {}
        lines.append(
            f"| {s['seed']} | {s['epochs']} | {_f(f, 'hand_contact')} / {_f(f, 'hand_contact_sector_min')} | "
            f"{_f(l100, 'hand_contact')} / {_f(pooled, 'hand_contact_sector_min')} | "
            f"{_f(l100, 'self_nrmse')} / {_f(l100, 'goal_nrmse')} | "
            f"{_f(l100, 'self_pc1_nrmse')} / {_f(l100, 'goal_pc1_nrmse')} | {_f(l100, 'arm_contact')} | "
            f"{_f(l100, 'clipped_share')} | {s['hand_contact_first_above_50']} | "
            f"{s['hand_contact_first_above_90']} | {s['arm_contact_first_above_50']} | "
            f"{s['arm_contact_first_above_90']} | {m['h']}/{m['f']}/{m['ec']}/{m['ea']}/{m['g']} |"
        )
    return "\n".join(lines) + "\n"
