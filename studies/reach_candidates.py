"""Compare continued reaching runs (``studies/reach_states.py --from``) against the reference run.

For each candidate directory and seed: the hand contact of the end sector (−90°…−60°), of all
sectors (occupancy-weighted) and of the worst sector, pooled over blocks of epochs, from the
candidate's metrics.json and, for the reference, from its results.json; then the end-sector
indicators of docs/design/reaching.md §11 at the candidate's last state (studies/reach_end_sector.py,
A = the state the candidate started from).

    python studies/reach_candidates.py --reference REF/results.json \\
        --start STATES/seed-{s}/state-00400.bin --seeds 0 3 --blocks 401-500 501-600 \\
        ref600=STATES600 eps0.2=CAND/eps0.2 ...
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
from reach_end_sector import load_state, measure_seed


def pooled(epochs: list[dict], lo: int, hi: int) -> tuple[float, float, float]:
    """(end sector, occupancy-weighted, worst sector) hand contact over epochs lo..hi."""
    sel = [e for e in epochs if lo <= e["epoch"] <= hi]
    s = np.sum([e["sector_samples"] for e in sel], axis=0)
    h = np.sum([e["sector_hand_contacts"] for e in sel], axis=0)
    rate = h / np.maximum(s, 1)
    return float(rate[0]), float(h.sum() / s.sum()), float(rate.min())


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--reference", type=Path, required=True, help="results.json of the reference run")
    ap.add_argument("--start", required=True, help="the state the candidates started from, {s} = seed")
    ap.add_argument("--seeds", type=int, nargs="+", required=True)
    ap.add_argument("--blocks", nargs="+", default=["401-500", "501-600"])
    ap.add_argument("candidates", nargs="+", metavar="NAME=DIR")
    a = ap.parse_args(argv)
    ref = {t["seed"]: t["epochs"] for t in json.loads(a.reference.read_text())["trials"]}
    blocks = [tuple(int(x) for x in b.split("-")) for b in a.blocks]
    keys = [
        "contact hB gB",
        "arm contact hB gB",
        "miss part B: self vs goal frame (world)",
        "overshoot B at the end, r_o 0.4-0.55 / 0.55-0.7 / 0.7-0.9",
    ]
    print(
        "| candidate | seed | "
        + " | ".join(f"end / all / worst, {lo}-{hi}" for lo, hi in blocks)
        + " | sectors, last block | goal / self / goal-PC1 / self-PC1 NRMSE, last block | "
        + " | ".join(keys)
        + " |"
    )
    for s in a.seeds:
        rows = [("reference", ref[s], None)]
        for c in a.candidates:
            name, _, d = c.partition("=")
            m = json.loads((Path(d) / f"seed-{s}" / "metrics.json").read_text())
            last = sorted((Path(d) / f"seed-{s}").glob("state-*.bin"))[-1]
            rows.append((name, ref[s][: m["epochs"][0]["epoch"] - 1] + m["epochs"], last))
        for name, epochs, last in rows:
            cells = []
            for lo, hi in blocks:
                if epochs[-1]["epoch"] < hi:
                    cells.append("-")
                    continue
                e, w, m_ = pooled(epochs, lo, hi)
                cells.append(f"{e:.3f} / {w:.3f} / {m_:.3f}")
            sel = [e for e in epochs if blocks[-1][0] <= e["epoch"] <= blocks[-1][1]]
            if sel:  # the six sectors of the last block, −90° (bottom) to 90° (top)
                sh = np.sum([e["sector_hand_contacts"] for e in sel], axis=0)
                cells.append(
                    " ".join(f"{v:.2f}" for v in sh / np.maximum(np.sum([e["sector_samples"] for e in sel], axis=0), 1))
                )
            else:
                cells.append("-")
            cells.append(
                " / ".join(
                    f"{np.mean([e[k] for e in sel]):.3f}" if sel else "-"
                    for k in ("goal_nrmse", "self_nrmse", "goal_pc1_nrmse", "self_pc1_nrmse")
                )
            )
            ind = ""
            if last is not None:
                r = measure_seed(load_state(a.start.format(s=s)), load_state(last), 3, "B")
                ind = " | ".join(" ".join(f"{v:.3f}" for v in r[k][:3]) for k in keys)
            print(f"| {name} | {s} | " + " | ".join(cells) + f" | {ind} |", flush=True)


if __name__ == "__main__":
    main()
