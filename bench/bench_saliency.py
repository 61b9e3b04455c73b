"""Benchmark: saliency rewards per second on one core, lga_cpp against the same pipeline written
in opencv-python (rendering included on both sides), measured in the same run.

    PYTHONPATH=python python3 bench/bench_saliency.py [--n 20000] [--repeat 3]

Target: >= 20,000 rewards/s (<= 50 µs each) for lga_cpp. The process is pinned to one
CPU and both OpenCV's are single-threaded; CPU time (process_time) is printed beside wall time
because the build machine is shared (wall time inflates under load, CPU time much less).
"""

from __future__ import annotations

import argparse
import os
import time

import cv2
import numpy as np

from lga_cpp import PlanarArm, SaliencyReward, sample_objects
from lga_cpp.reaching.perception import SALIENCY_NORMALISER

SHIFT = 4
SCALE = 1 << SHIFT


def _fp(p):
    return (int(round(p[0] * SCALE)), int(round(p[1] * SCALE)))


class Cv2Reward:
    """The renderer and saliency reward in opencv-python (buffers reused where cv2 allows)."""

    def __init__(self, arm: PlanarArm, C: float = SALIENCY_NORMALISER):
        self.arm, self.C = arm, C
        self.prim = np.zeros((48, 48), np.uint8)
        self.arm8 = np.zeros((48, 48), np.uint8)
        self.obj8 = np.zeros((48, 48), np.uint8)

    def reward(self, q, o):
        P = self.arm.joints(q)
        px = np.column_stack([24 + 24 * P[:, 0], 24 - 24 * P[:, 1]])
        self.arm8[:] = 0
        for k in range(3):
            self.prim[:] = 0
            cv2.line(self.prim, _fp(px[k]), _fp(px[k + 1]), 255, 1, cv2.LINE_AA, SHIFT)
            np.maximum(self.arm8, self.prim, out=self.arm8)
        self.prim[:] = 0
        cv2.circle(self.prim, _fp(px[3]), int(round(2.5 * SCALE)), 255, -1, cv2.LINE_AA, SHIFT)
        np.maximum(self.arm8, self.prim, out=self.arm8)
        self.obj8[:] = 0
        c = (24 + 24 * o[0], 24 - 24 * o[1])
        cv2.circle(self.obj8, _fp(c), int(round(2.4 * SCALE)), 255, -1, cv2.LINE_AA, SHIFT)
        img = self.arm8.astype(np.float32) * np.float32(0.5 / 255) + self.obj8.astype(np.float32) * np.float32(1 / 255)
        L = [img]
        for _ in range(4):
            L.append(cv2.pyrDown(L[-1]))
        U = []
        for k, lev in enumerate(L):
            u = lev
            for _ in range(k):
                u = cv2.pyrUp(u)
            U.append(u)
        S = np.zeros_like(img)
        for i in range(5):
            for j in range(i + 1, 5):
                S += cv2.absdiff(U[i], U[j])
        Sm = cv2.GaussianBlur(S, (0, 0), 10, borderType=cv2.BORDER_CONSTANT)
        return float(Sm.max()) / self.C


def timed(fn):
    w0, c0 = time.perf_counter(), time.process_time()
    out = fn()
    return out, time.perf_counter() - w0, time.process_time() - c0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=20000, help="rewards per lga_cpp measurement")
    ap.add_argument("--n-peer", type=int, default=2000, help="rewards per opencv-python measurement")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    if hasattr(os, "sched_setaffinity"):
        cpu = sorted(os.sched_getaffinity(0))[0]
        os.sched_setaffinity(0, {cpu})
    cv2.setNumThreads(1)
    rng = np.random.default_rng(args.seed)
    arm = PlanarArm()
    ours = SaliencyReward()  # calls cv::setNumThreads(1)
    peer = Cv2Reward(arm)
    Q = rng.uniform(arm.lower, arm.upper, size=(args.n, 3))
    O = sample_objects(args.n, rng)

    # Agreement first (same rewards up to float rounding).
    r_ours = ours.rewards(Q[:200], O[:200])
    r_peer = np.array([peer.reward(q, o) for q, o in zip(Q[:200], O[:200])])
    print(f"agreement on 200 scenes: max |r_lga_cpp - r_opencv_python| = {np.abs(r_ours - r_peer).max():.2e}")

    best = {
        "lga_cpp batched": (np.inf, np.inf),
        "lga_cpp reward() loop": (np.inf, np.inf),
        "opencv-python": (np.inf, np.inf),
    }
    for _ in range(args.repeat):
        _, w, c = timed(lambda: ours.rewards(Q, O))
        best["lga_cpp batched"] = min(best["lga_cpp batched"], (c / args.n, w / args.n))
        m = args.n_peer
        _, w, c = timed(lambda: [ours.reward(q, o) for q, o in zip(Q[:m], O[:m])])
        best["lga_cpp reward() loop"] = min(best["lga_cpp reward() loop"], (c / m, w / m))
        _, w, c = timed(lambda: [peer.reward(q, o) for q, o in zip(Q[:m], O[:m])])
        best["opencv-python"] = min(best["opencv-python"], (c / m, w / m))
    print(f"{'pipeline (render + saliency)':<28} {'CPU µs/reward':>14} {'rewards/s (CPU)':>16} {'wall µs/reward':>15}")
    for k, (c, w) in best.items():
        print(f"{k:<28} {c * 1e6:14.2f} {1 / c:16.0f} {w * 1e6:15.2f}")
    ratio = best["opencv-python"][0] / best["lga_cpp batched"][0]
    rate = 1 / best["lga_cpp batched"][0]
    print(f"speed-up lga_cpp batched over opencv-python (CPU time): {ratio:.1f}x")
    print(f"target >= 20,000 rewards/s: {'met' if rate >= 20000 else 'MISSED'} ({rate:.0f}/s)")


if __name__ == "__main__":
    main()
