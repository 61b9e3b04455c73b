"""Regenerate a reaching trial's complete states at chosen epochs (deterministic per seed).

`lga reach` keeps only the newest checkpoints; this study re-runs one trial of the default
configuration (or with ``--set NAME=VALUE`` overrides), or continues a saved state, and writes
``exp.save()`` to ``OUT/seed-S/state-EEEEE.bin`` at the epochs given, plus the per-epoch metrics
(``metrics.json``: the same records as a results.json trial). Used by ``studies/reach_end_sector.py``
(docs/design/reaching.md §11).

    python studies/reach_states.py --seed 0 --epochs 300 400 500 --out STATES
    python studies/reach_states.py --seed 0 --from STATES/seed-0/state-00400.bin \
        --epochs 500 600 --set gb_eta=0.01 --out CONT
"""

from __future__ import annotations

import argparse
import json
import struct
import time
from dataclasses import replace
from pathlib import Path

from lga_cpp import _core
from lga_cpp.reaching.config import ReachingConfig, make_params
from lga_cpp.reaching.metrics import epoch_metrics


def _value(text: str):
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    if text in ("true", "false"):
        return text == "true"
    raise ValueError(f"--set: cannot read value {text!r}")


def parse_sets(items: list[str]) -> dict:
    out = {}
    for item in items:
        name, sep, text = item.partition("=")
        if not sep:
            raise ValueError(f"--set needs NAME=VALUE, got {item!r}")
        out[name] = _value(text)
    return out


_SECTIONS = (b"ReachingExperiment/", b"ObjectMotion/", b"OnlineLGA", b"GoalBabbling")


def _section(data: bytes, pos: int) -> tuple[bytes, int]:
    """The section tag that last starts before ``pos`` and ``pos``'s offset from it."""
    best = (b"", pos)
    for tag in _SECTIONS:
        at = data.rfind(tag, 0, pos)
        if at >= 0 and pos - at < best[1]:
            best = (tag, pos - at)
    return best


def with_params(state: bytes, seed: int, sets: dict) -> bytes:
    """A saved state whose parameters carry the overrides ``sets`` from here on (a continued run
    with other parameters). The state stores each parameter as a little-endian double, once in
    ReachingParams and again in the part that uses it (object motion, goal babbling, ...); the
    places are found in the fresh states of the default and of the overridden configuration (old
    resp. new value), located relative to their section tag, and only those bytes are replaced.
    Checked by reading the parameters back."""
    if not sets:
        return state
    defaults = ReachingConfig()
    base = _core.ReachingExperiment(make_params(defaults), int(seed)).save()
    mod = _core.ReachingExperiment(make_params(replace(defaults, **sets)), int(seed)).save()
    head = bytearray(state)
    for name, value in sets.items():
        old, new = struct.pack("<d", float(getattr(defaults, name))), struct.pack("<d", float(value))
        n = min(len(base), len(mod)) - 8
        places = [i for i in range(n) if base[i : i + 8] == old and mod[i : i + 8] == new]
        if not places:
            raise ValueError(f"--set {name}={value}: no stored copy of {name} found in the state")
        for i in places:
            tag, off = _section(base, i)
            j = head.find(tag) + off if tag else i
            if head[j : j + 8] != old:
                raise ValueError(f"--set {name}: the state does not hold the default {name} at its place")
            head[j : j + 8] = new
    exp = _core.ReachingExperiment.from_bytes(bytes(head))
    for name, value in sets.items():
        got = getattr(exp.params, name)
        if got != value:
            raise ValueError(f"--set {name}={value}: the continued state has {name} = {got}")
    return bytes(head)


def run(seed: int, epochs: list[int], out: Path, sets: dict, start: Path | None) -> None:
    config = replace(ReachingConfig(), **sets)
    params = make_params(config)
    if start is not None:
        exp = _core.ReachingExperiment.from_bytes(with_params(start.read_bytes(), seed, sets))
    else:
        exp = _core.ReachingExperiment(params, int(seed))
    d = out / f"seed-{seed}"
    d.mkdir(parents=True, exist_ok=True)
    metrics = []
    angle_range = (config.object_angle_min, config.object_angle_max)
    t0 = time.perf_counter()
    while exp.epochs < max(epochs):
        rec = exp.run_epoch()
        metrics.append(
            epoch_metrics(rec["epoch"], rec["samples"], rec, angle_range=angle_range, limits=exp.joint_limits)
        )
        if rec["epoch"] in epochs:
            (d / f"state-{rec['epoch']:05d}.bin").write_bytes(exp.save())
            (d / "metrics.json").write_text(json.dumps({"sets": sets, "epochs": metrics}))
            print(
                f"seed {seed} epoch {rec['epoch']} hand {metrics[-1]['hand_contact']:.3f} "
                f"{time.perf_counter() - t0:.0f}s",
                flush=True,
            )


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seed", type=int, required=True)
    ap.add_argument("--epochs", type=int, nargs="+", required=True)
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--from", dest="start", type=Path, default=None, help="a state written by this study")
    ap.add_argument("--set", dest="sets", action="append", default=[], metavar="NAME=VALUE")
    a = ap.parse_args(argv)
    run(a.seed, sorted(a.epochs), a.out, parse_sets(a.sets), a.start)


if __name__ == "__main__":
    main()
