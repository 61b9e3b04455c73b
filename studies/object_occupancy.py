"""Where the moving object of the reaching experiment spends its time (docs/design/reaching.md §1, §10).

Runs ObjectMotion (the experiment's object path) for ``--steps`` steps and prints the share of the
samples per angle sector (six equal sectors of the region) and per radius ring (0.1 wide), the
rings' shares of the region's area, and how often and for how long the object visits the two end
sectors.

    PYTHONPATH=python python3 studies/object_occupancy.py [--angle-min -1.5707963 --angle-max 1.5707963]
        [--angle-exponent 1.0] [--steps 1000000] [--seed 0]
"""

from __future__ import annotations

import argparse

import numpy as np

from lga_cpp import ObjectMotion
from lga_cpp.reaching.metrics import N_SECTORS, object_sectors


def occupancy(path: np.ndarray, r_min: float, r_max: float, angle_min: float, angle_max: float) -> dict:
    """Sector and ring shares of the positions ``path`` (N, 2), and the visits of the end sectors:
    {"sectors", "rings": [(from, to, share, area share)], "end_entries_per_1000", "end_visit_steps"}."""
    sector = object_sectors(path, N_SECTORS, angle_min, angle_max)
    sectors = np.bincount(sector, minlength=N_SECTORS) / len(path)
    rad = np.hypot(path[:, 0], path[:, 1])
    edges = np.arange(r_min, r_max + 1e-9, 0.1)
    area = np.diff(edges**2) / (r_max**2 - r_min**2)
    counts = np.histogram(rad, bins=edges)[0] / len(path)
    rings = [(float(a), float(b), float(c), float(s)) for a, b, c, s in zip(edges[:-1], edges[1:], counts, area)]
    at_end = (sector == 0) | (sector == N_SECTORS - 1)
    entries = int(np.sum(at_end[1:] & ~at_end[:-1]))
    return {
        "sectors": sectors.tolist(),
        "rings": rings,
        "end_entries_per_1000": 1000.0 * entries / len(path),
        "end_visit_steps": float(at_end.sum() / max(entries, 1)),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--r-min", type=float, default=0.4)
    ap.add_argument("--r-max", type=float, default=0.9)
    ap.add_argument("--angle-min", type=float, default=-np.pi / 2)
    ap.add_argument("--angle-max", type=float, default=np.pi / 2)
    ap.add_argument("--angle-exponent", type=float, default=1.0)
    ap.add_argument("--speed", type=float, default=0.02)
    ap.add_argument("--steps", type=int, default=1_000_000)
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args()
    m = ObjectMotion(a.r_min, a.r_max, a.angle_min, a.angle_max, a.speed, a.seed, a.angle_exponent)
    d = occupancy(m.path(a.steps), a.r_min, a.r_max, a.angle_min, a.angle_max)
    print(f"angle exponent {a.angle_exponent:g}, {a.steps} steps")
    print("sector shares (%): " + " / ".join(f"{100 * s:.1f}" for s in d["sectors"]))
    print(
        "ring shares (%), by area in brackets: "
        + ", ".join(f"{lo:.1f}-{hi:.1f} {100 * s:.1f} ({100 * ar:.1f})" for lo, hi, s, ar in d["rings"])
    )
    print(
        f"end sectors: {d['end_entries_per_1000']:.2f} entries per 1000 steps, {d['end_visit_steps']:.1f} steps per visit"
    )


if __name__ == "__main__":
    main()
