"""Hand contact per block of 100 epochs of runs from scratch (``studies/reach_states.py`` metrics.json)
against the reference run's results.json: end sector (−90°…−60°) / occupancy-weighted / worst sector,
and the mean self and goal NRMSE of each block.

    python studies/reach_blocks.py --reference REF/results.json --seeds 3 \\
        C0.43=RUNS/scratch_C0.43 ea1.0=RUNS/scratch_ea1.0
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np


def block(epochs: list[dict], lo: int, hi: int) -> str:
    sel = [e for e in epochs if lo <= e["epoch"] <= hi]
    s = np.sum([e["sector_samples"] for e in sel], axis=0)
    h = np.sum([e["sector_hand_contacts"] for e in sel], axis=0)
    r = h / np.maximum(s, 1)
    nr = np.mean([e["self_nrmse"] for e in sel]), np.mean([e["goal_nrmse"] for e in sel])
    return f"{r[0]:.2f} / {h.sum() / s.sum():.2f} / {r.min():.2f} ({nr[0]:.2f}, {nr[1]:.2f})"


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--reference", type=Path, required=True)
    ap.add_argument("--seeds", type=int, nargs="+", required=True)
    ap.add_argument("runs", nargs="+", metavar="NAME=DIR")
    a = ap.parse_args(argv)
    ref = {t["seed"]: t["epochs"] for t in json.loads(a.reference.read_text())["trials"]}
    for s in a.seeds:
        rows = [("reference", ref[s])]
        for r in a.runs:
            name, _, d = r.partition("=")
            f = Path(d) / f"seed-{s}" / "metrics.json"
            if f.exists():
                rows.append((name, json.loads(f.read_text())["epochs"]))
        n = max(len(e) for _, e in rows[1:]) if len(rows) > 1 else 0
        print(f"seed {s}: end / all / worst (self, goal NRMSE) per block")
        for name, epochs in rows:
            cells = [block(epochs, lo, lo + 99) for lo in range(1, n + 1, 100) if epochs[-1]["epoch"] >= lo + 99]
            print(f"| {name} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
