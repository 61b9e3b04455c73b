"""Per-update cost of OnlineLGA on a realistic model population (the reaching experiment's hot path).

The population is grown as in the experiment: contexts c = (o; x_{t-1}; eps) with the object o
moving in the upper half-annulus 0.4 <= |o| <= 0.9, the previous hand position and two N(0, 0.5^2)
noise dimensions; actions a random walk in the joint limits (like goal babbling's exploration); a
saliency-like surrogate reward (0.6 + 0.35 exp(-|hand - o|^2 / (2 * 0.1^2))). After growing, a
consolidation replay (10,000 stored samples in random order, 10 passes = 100,000 updates) is timed.

Peers measured in the same run, on copies of the same grown model:
  * the same C++ update with brute-force neighbour search (what a prototype of the loop did, ~33 us
    per replay update in numba with ~1,700 e^_c models);
  * each grid variant ('occupied_cells', 'neighbour_cells') separately;
  * a NumPy implementation of the same update (vectorised over all models; a Python prototype);
  * OnlineLGA.replay, the consolidation loop with the replay memo (the experiment's path).
Times are CPU time of this process (time.process_time: the machine is shared), single-threaded.
Prints us/update and ratios. Usage: python3 bench/bench_online_lga.py [--grow 100000] [--seed 0]
"""

from __future__ import annotations

import argparse
import copy
import time

import numpy as np

from lga_cpp import OnlineLGA

LOWER = np.array([-np.pi, -np.pi / 2, -np.pi / 2])
UPPER = -LOWER


def hand(a: np.ndarray) -> np.ndarray:
    th = np.cumsum(a, axis=-1)
    return np.stack([np.cos(th).sum(-1), np.sin(th).sum(-1)], -1) / 3.0


def stream(n: int, rng: np.random.Generator):
    """Contexts, actions, rewards of n consecutive steps."""
    C = np.empty((n, 6))
    A = np.empty((n, 3))
    o = np.array([0.0, 0.6])
    target = o.copy()
    a = np.array([0.0, np.pi / 4, np.pi / 4])
    x_prev = hand(a)
    for t in range(n):
        if np.linalg.norm(target - o) < 0.02:
            rad = np.sqrt(rng.uniform(0.4**2, 0.9**2))
            ang = rng.uniform(0, np.pi)
            target = rad * np.array([np.cos(ang), np.sin(ang)])
        d = target - o
        o = o + d * min(1.0, 0.02 / np.linalg.norm(d))
        a = np.clip(a + rng.normal(0, 0.08, 3), LOWER, UPPER)
        C[t, :2], C[t, 2:4], C[t, 4:] = o, x_prev, rng.normal(0, 0.5, 2)
        A[t] = a
        x_prev = hand(a)
    R = 0.6 + 0.35 * np.exp(-((hand(A) - C[:, :2]) ** 2).sum(1) / (2 * 0.1**2)) + rng.normal(0, 0.02, n)
    return C, A, R


class NumpyLGA:
    """The same update in NumPy over all models (no cutoff), built from an OnlineLGA's maps."""

    def __init__(self, m: OnlineLGA):
        p = m.params
        self.eta_d, self.eta_c, self.eps = p["eta_d"], p["eta_c"], p["epsilon"]
        self.maps = []
        for lm in (m.h, m.f, m.ec, m.ea):
            self.maps.append(dict(c=lm.centres.copy(), o=lm.offsets.copy(), M=lm.matrices.copy(), r2=lm.radius**2))
        self.k = m.bias

    @staticmethod
    def _eval(mp, x):
        d = x - mp["c"]
        z = -(d * d).sum(1) / mp["r2"]
        phi = np.exp(z - z.max())
        phi /= phi.sum()
        y = phi @ (mp["o"] + np.einsum("kij,kj->ki", mp["M"], d))
        return phi, d, y

    @staticmethod
    def _step(mp, phi, d, u, eta):
        mp["o"] += eta * phi[:, None] * u[None, :]
        mp["M"] += eta * phi[:, None, None] * u[None, :, None] * d[:, None, :]

    def update(self, c, a, r):
        h, f, ec, ea = self.maps
        ph, dh, xs = self._eval(h, c)
        pf, df, xh = self._eval(f, a)
        pc, dc, ehc = self._eval(ec, c)
        pa, da, eha = self._eval(ea, a)
        diff = xs - xh
        e = r - (-(diff @ diff) + ehc[0] + eha[0] + self.k)
        s = e + self.eps * (eha[0] + ehc[0])
        self._step(f, pf, df, s * diff, self.eta_d)
        self._step(h, ph, dh, -s * diff, self.eta_d)
        self._step(ea, pa, da, np.array([e - self.eps * eha[0]]), self.eta_c)
        self._step(ec, pc, dc, np.array([e - self.eps * ehc[0]]), self.eta_c)
        self.k += self.eta_c * e
        return e


def time_replay(m: OnlineLGA, C, A, R, order) -> float:
    t0 = time.process_time()
    m.update_many(C[order], A[order], R[order])
    return (time.process_time() - t0) / len(order) * 1e6


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--grow", type=int, default=100_000, help="online updates before timing")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    C, A, R = stream(args.grow, rng)
    m = OnlineLGA(seed=args.seed)
    t0 = time.process_time()
    m.update_many(C, A, R)
    grow_us = (time.process_time() - t0) / args.grow * 1e6
    print(f"grown with {args.grow} online updates ({grow_us:.2f} us/update incl. insertions)")
    print(f"model counts: {m.model_counts}")
    # Consolidation replay: the last 10,000 samples, 10 passes in random order.
    Cs, As, Rs = C[-10_000:], A[-10_000:], R[-10_000:]
    order = np.concatenate([rng.permutation(10_000) for _ in range(10)])
    results = {}
    for mode in ["auto", "occupied_cells", "neighbour_cells", "brute"]:
        mm = copy.deepcopy(m)
        mm.set_neighbour_search(mode)
        n = len(order) if mode != "brute" else 20_000
        results[mode] = time_replay(mm, Cs, As, Rs, order[:n])
    # The consolidation as the experiment runs it: OnlineLGA.replay (same kind of updates, each
    # sample's neighbour sets reused from its second visit on).
    mm = copy.deepcopy(m)
    t0 = time.process_time()
    mm.replay(Cs, As, Rs, passes=10, seed=args.seed)
    results["replay() with memo"] = (time.process_time() - t0) / (10 * len(Cs)) * 1e6
    npl = NumpyLGA(m)
    n_np = 300
    t0 = time.process_time()
    for i in order[:n_np]:
        npl.update(Cs[i], As[i], Rs[i])
    results["numpy (all models)"] = (time.process_time() - t0) / n_np * 1e6
    base = results["auto"]
    print(f"replay update cost (us/update), {len(order)} updates for the grid modes:")
    for k, v in results.items():
        print(f"  {k:22s} {v:9.2f} us   ratio to auto {v / base:7.2f}")
    memo = results["replay() with memo"]
    print(
        f"full trial estimate (1e6 online + 1e8 replay updates): {(1e6 * grow_us + 1e8 * memo) / 1e6 / 60:.1f} min "
        f"with replay(), {(1e6 * grow_us + 1e8 * base) / 1e6 / 60:.1f} min with plain updates"
    )


if __name__ == "__main__":
    main()
