"""Measure the saliency normaliser C of SaliencyReward (the constant kSaliencyNormaliser).

Procedure (docs/saliency.md): objects uniform by area in the object region (default the scene of
``lga reach``: angles -90° ... 90°, 0.4 <= |o| <= 0.9), postures uniform within the joint limits
(q1 in [-pi, pi], q2, q3 in [-distal_limit, distal_limit]); C is the 99th percentile of max Ŝ (the unnormalised
reward) over the scenes with hand contact (‖hand − o‖ <= 0.1 + 2.5/24), so that hand-contact
rewards lie in [0, 1] up to the top percent. Also prints the overall maximum of max Ŝ / C.

    PYTHONPATH=python python3 studies/saliency_normaliser.py [--objects 100] [--postures 2000] [--seed 0]
        [--angle-min A --angle-max B] [--distal-limit L] [--hand-intensity H]
"""

from __future__ import annotations

import argparse

import numpy as np

from lga_cpp import PlanarArm, SaliencyReward, SceneRenderer
from lga_cpp.reaching.config import ReachingConfig
from lga_cpp.reaching.perception import sample_objects


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--objects", type=int, default=100)
    ap.add_argument("--postures", type=int, default=2000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--percentile", type=float, default=99.0)
    cfg = ReachingConfig()
    ap.add_argument("--angle-min", type=float, default=cfg.object_angle_min)
    ap.add_argument("--angle-max", type=float, default=cfg.object_angle_max)
    ap.add_argument("--distal-limit", type=float, default=cfg.distal_limit)
    ap.add_argument("--hand-intensity", type=float, default=cfg.hand_intensity)
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    lim = args.distal_limit
    arm = PlanarArm(lower=[-np.pi, -lim, -lim], upper=[np.pi, lim, lim])
    renderer = SceneRenderer(arm, hand_intensity=args.hand_intensity)
    raw = SaliencyReward(renderer, normaliser=1.0)  # rewards = max Ŝ
    objs = sample_objects(args.objects, rng, angle_min=args.angle_min, angle_max=args.angle_max)
    sal_contact, sal_all = [], []
    for o in objs:
        Q = rng.uniform(arm.lower, arm.upper, size=(args.postures, 3))
        s = raw.rewards(Q, o)
        c = arm.hand_contact(Q, o)
        sal_contact.append(s[c])
        sal_all.append(s)
    sc = np.concatenate(sal_contact)
    sa = np.concatenate(sal_all)
    C = float(np.percentile(sc, args.percentile))
    print(f"scenes {sa.size}, with hand contact {sc.size}")
    print(
        f"max-saliency with hand contact: median {np.median(sc):.4f}, p{args.percentile:g} {C:.4f}, max {sc.max():.4f}"
    )
    print(f"C = {C:.4f}; overall max reward max(Ŝ)/C = {sa.max() / C:.4f}, min = {sa.min() / C:.4f}")


if __name__ == "__main__":
    main()
